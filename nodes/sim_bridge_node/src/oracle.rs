//! The oracle: the internal wrench (24) of the TRUE coupling wrenches at the TRUE grasps (object axes),
//! per arm, after every published step, any team size. What no node can know (a node sees its sensor's
//! noisy, filtered wrench at its estimated grasp) and what the tests judge a team and a stop by: the peaks
//! (the bench's check that a team settles rather than fights itself), the value at a safe stop and the
//! largest after it (the summary's `fault.internal_forces`), and the peak per 0.1 s window (the force before
//! and after an event that stops nothing, a stalled process the team rides through).

use coop_world::World;
use nalgebra::{Vector3, Vector6};

/// Steps per window of [`TrueInternalForces::window_peak_force`]: 0.1 s at the paper's 1 kHz.
pub const FORCE_WINDOW_STEPS: u64 = 100;

/// Windows of [`TrueInternalForces::window_peak_force`] kept: 10 min at 1 kHz (48 KB, reserved at the
/// first step); the steps after them are in the peaks but in no window.
pub const FORCE_WINDOWS: usize = 6000;

/// The true internal forces of a run (model: the world; data: this, filled by [`Self::track`]). Buffers
/// are sized at the first step; no allocation after that.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrueInternalForces {
    /// True grasp points rho_i (object frame), fixed at the first step.
    rho: Vec<Vector3<f64>>,
    /// Workspace: the coupling wrenches of the step, object axes.
    f: Vec<Vector6<f64>>,
    /// Workspace: their internal part (24).
    internal: Vec<Vector6<f64>>,
    /// |f_int,i| of each arm at the last step tracked (0 after a resume until the next step).
    pub force: Vec<f64>,
    /// |mu_int,i| of each arm at the last step tracked.
    pub torque: Vec<f64>,
    /// Largest |f_int,i| of each arm over the run (NaN once any was NaN).
    pub peak_force: Vec<f64>,
    /// Step of each arm's largest |f_int,i|.
    pub peak_force_step: Vec<u64>,
    /// Largest |mu_int,i| of each arm over the run.
    pub peak_torque: Vec<f64>,
    /// Largest |f_int,i| of any arm over steps `w FORCE_WINDOW_STEPS ..< (w + 1) FORCE_WINDOW_STEPS`,
    /// window `w` (0 for a window no step was tracked in).
    pub window_peak_force: Vec<f64>,
    /// |f_int,i| of each arm at the (first) safe stop: the step last tracked when it came ([`Self::mark_stop`]).
    pub force_at_stop: Option<Vec<f64>>,
    /// Largest |f_int,i| of each arm after the safe stop (the controlled stop and the hold).
    pub peak_force_after_stop: Vec<f64>,
    /// Steps tracked.
    pub steps: u64,
}

impl TrueInternalForces {
    /// Sized for `world`'s arms (no step tracked yet).
    pub fn new(world: &World) -> TrueInternalForces {
        let mut f = TrueInternalForces::default();
        f.size_for(world);
        f
    }

    fn size_for(&mut self, world: &World) {
        let n = world.num_arms();
        self.rho = (0..n).map(|i| world.true_grasp(i).rho).collect();
        self.f = vec![Vector6::zeros(); n];
        self.internal = vec![Vector6::zeros(); n];
        self.force = vec![0.0; n];
        self.torque = vec![0.0; n];
        self.peak_force = vec![0.0; n];
        self.peak_force_step = vec![0; n];
        self.peak_torque = vec![0.0; n];
        self.peak_force_after_stop = vec![0.0; n];
        self.window_peak_force = Vec::with_capacity(FORCE_WINDOWS);
    }

    /// Evaluates the world's current state, that of step `k`. Allocation free (but for a first call on a
    /// default-built one, which sizes it).
    pub fn track(&mut self, world: &World, k: u64) {
        let n = world.num_arms();
        if self.rho.len() != n {
            self.size_for(world);
        }
        for i in 0..n {
            self.f[i] = world.coupling_wrench_object(i);
        }
        // sizes match by construction (buffers sized above); a zero-arm world has nothing to track
        let _ = coop_control::team::internal_wrench(&self.rho, &self.f, &mut self.internal);
        for i in 0..n {
            let fa = self.internal[i].fixed_rows::<3>(0).norm();
            let ta = self.internal[i].fixed_rows::<3>(3).norm();
            self.note_arm(i, fa, ta, k);
        }
        self.note_window(k);
        self.steps += 1;
    }

    /// Arm `i`'s |f_int,i| = `fa` and |mu_int,i| = `ta` at step `k`.
    fn note_arm(&mut self, i: usize, fa: f64, ta: f64, k: u64) {
        self.force[i] = fa;
        self.torque[i] = ta;
        if fa > self.peak_force[i] || fa.is_nan() {
            self.peak_force[i] = fa;
            self.peak_force_step[i] = k;
        }
        self.peak_torque[i] = self.peak_torque[i].max(ta);
        if self.force_at_stop.is_some() {
            self.peak_force_after_stop[i] = self.peak_force_after_stop[i].max(fa);
        }
    }

    /// Folds the last forces (those of step `k`) into `k`'s window.
    fn note_window(&mut self, k: u64) {
        let w = (k / FORCE_WINDOW_STEPS) as usize;
        if w < FORCE_WINDOWS {
            if self.window_peak_force.len() <= w {
                // within the capacity reserved at the first step: no allocation
                self.window_peak_force.resize(w + 1, 0.0);
            }
            let peak = &mut self.window_peak_force[w];
            for &a in &self.force {
                if a > *peak || a.is_nan() {
                    *peak = a;
                }
            }
        }
    }

    /// The team stopped at the step last tracked: its forces are the forces at the stop (the first stop's;
    /// later stops of the run keep them).
    pub fn mark_stop(&mut self) {
        if self.force_at_stop.is_none() {
            self.force_at_stop = Some(self.force.clone());
        }
    }

    /// Forgets the latest values (after a resume).
    pub fn reset_latest(&mut self) {
        self.force.iter_mut().for_each(|x| *x = 0.0);
        self.torque.iter_mut().for_each(|x| *x = 0.0);
    }

    /// The summary's `internal_forces`: the run's peaks, the last values and the window peaks.
    pub fn to_json(&self) -> serde_json::Value {
        let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
        serde_json::json!({
            "steps": self.steps,
            "peak_force_n": self.peak_force,
            "last_force_n": self.force,
            "max_peak_force_n": max(&self.peak_force),
            "max_last_force_n": max(&self.force),
            "window_steps": FORCE_WINDOW_STEPS,
            "window_peak_force_n": self.window_peak_force,
        })
    }

    /// The summary's `fault.internal_forces`: per arm (named by `arms`), the peaks, the last value, the
    /// value at the stop and the largest after it.
    pub fn fault_json(&self, arms: &[String]) -> serde_json::Value {
        let per_arm: Vec<serde_json::Value> = arms
            .iter()
            .enumerate()
            .map(|(i, a)| {
                serde_json::json!({
                    "arm": a,
                    "peak_internal_force": self.peak_force.get(i),
                    "peak_internal_force_step": self.peak_force_step.get(i),
                    "peak_internal_torque": self.peak_torque.get(i),
                    "last_internal_force": self.force.get(i),
                    "internal_force_at_stop": self.force_at_stop.as_ref().and_then(|f| f.get(i)),
                    "peak_internal_force_after_stop":
                        self.force_at_stop.as_ref().and(self.peak_force_after_stop.get(i)),
                })
            })
            .collect();
        serde_json::Value::from(per_arm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_peaks_hold_the_largest_force_of_any_arm_per_window() {
        let mut f = TrueInternalForces {
            window_peak_force: Vec::with_capacity(FORCE_WINDOWS),
            ..Default::default()
        };
        let w = FORCE_WINDOW_STEPS;
        for (k, forces) in [
            (0, [1.0, 2.0]),
            (w - 1, [3.0, 0.5]),
            (w, [0.2, 0.1]),
            (3 * w + 5, [0.0, 7.0]),
        ] {
            f.force = forces.to_vec();
            f.note_window(k);
        }
        // a window no step fell in (the second and third here) is 0
        assert_eq!(f.window_peak_force, vec![3.0, 0.2, 0.0, 7.0]);
        // a step past the kept windows is in no window and allocates nothing
        let cap = f.window_peak_force.capacity();
        f.note_window(FORCE_WINDOWS as u64 * w);
        assert_eq!(f.window_peak_force.len(), 4);
        assert_eq!(f.window_peak_force.capacity(), cap);
        f.force = vec![f64::NAN, 1.0];
        f.note_window(0);
        assert!(f.window_peak_force[0].is_nan());
    }

    #[test]
    fn the_force_at_the_first_stop_is_kept_and_the_peak_after_it_counts_from_there() {
        let mut f = TrueInternalForces {
            force: vec![0.0],
            torque: vec![0.0],
            peak_force: vec![0.0],
            peak_force_step: vec![0],
            peak_torque: vec![0.0],
            peak_force_after_stop: vec![0.0],
            ..Default::default()
        };
        f.note_arm(0, 4.0, 0.5, 10); // before the stop: in the run's peak, not in the peak after it
        f.note_arm(0, 1.0, 0.1, 11);
        f.mark_stop();
        f.note_arm(0, 3.0, 0.2, 12);
        f.note_arm(0, 2.0, 0.1, 13);
        f.mark_stop(); // a later stop keeps the first one's forces
        let j = f.fault_json(&["arm1".to_string()]);
        assert_eq!(j[0]["arm"], "arm1");
        assert_eq!(j[0]["internal_force_at_stop"], 1.0);
        assert_eq!(j[0]["peak_internal_force_after_stop"], 3.0);
        assert_eq!(j[0]["peak_internal_force"], 4.0);
        assert_eq!(j[0]["peak_internal_force_step"], 10);
        assert_eq!(j[0]["peak_internal_torque"], 0.5);
        assert_eq!(j[0]["last_internal_force"], 2.0);
        // no stop: neither the value at it nor a peak after it
        let none = TrueInternalForces::default().fault_json(&["arm1".to_string()]);
        assert!(none[0]["internal_force_at_stop"].is_null());
        assert!(none[0]["peak_internal_force_after_stop"].is_null());
    }
}

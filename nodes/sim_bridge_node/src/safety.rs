//! The team's safe stop, decided by the sim bridge (it owns the world and sees every input of a step):
//!
//! - **silence**: a watchdog per input source (every arm's `joint_reference`, every platform's `cmd_vel`, the
//!   object trajectory's desired twist) remembers the wall time of its last message. After RUNNING, when the
//!   inputs of a step have not all arrived within `stale_stop_timeout` (wall clock: in lockstep the sim would
//!   otherwise wait forever; in realtime the sources whose last message is older), the team stops, naming
//!   the sources that went silent, longest silent first.
//! - **internal force**: after every world step, the internal part (24) of the TRUE coupling wrenches at the
//!   TRUE grasps (object axes); `|f_int|` above `internal_force_limit` or `|mu_int|` above
//!   `internal_torque_limit` at any arm stops the team.
//!
//! Stopped: status STOPPED with the reason and `arm_fault[]`, then a **controlled stop** (stop category 1):
//! the object trajectory node decelerates the desired object motion along its path to rest
//! (`coop_control::controlled_stop`), every live arm's impedance law keeps running on its live joint
//! references (the compliance is what protects the object) and the base coordinators' cmd_vel keep
//! driving the platforms; a silent arm's last reference and a silent coordinator's zero velocity stand in
//! for the silent node (every arm over a force limit is flagged in `arm_fault[]`; holding such an arm
//! at once was measured worse: 10.3 N instead of 4.0 N after a 4 N stop of the biased paper team, its
//! platform's deceleration then pulled on the object). Once the desired twist is zero and every platform is at rest
//! ([`REST_LINEAR_SPEED`], [`REST_ANGULAR_SPEED`]), or [`MAX_STOP_TIME`] after the stop, every arm is held
//! at its reference and the platforms get zero velocity (realtime: the world keeps stepping so; lockstep:
//! the world is frozen there, simulated time does not advance). A silent trajectory node, or a lockstep
//! team whose step cannot complete (a silent node), is held at once. A std_msgs/String on `/team/resume`
//! (reliable, volatile: an old command never resumes a later fault) resumes the team if every arm answers
//! again; restarting a node alone never does. Without a resume within `fault_hold_time` (wall) the run ends
//! with the fault (exit code 3).

use std::time::{Duration, Instant};

use coop_control::team::internal_wrench;
use coop_world::World;
use nalgebra::{Vector3, Vector6};

/// A controlled stop holds the references once every platform moves slower than this (m/s) ...
pub const REST_LINEAR_SPEED: f64 = 0.005;
/// ... and turns slower than this (rad/s), with the desired object twist zero.
pub const REST_ANGULAR_SPEED: f64 = 0.01;
/// A controlled stop holds the references at the latest this long after the stop (simulated s), at
/// rest or not (the paper's figure eight stops in 0.39 s at the default 0.2 m/s^2).
pub const MAX_STOP_TIME: f64 = 3.0;

/// A gap between two turns of the sim bridge's loop longer than this means the sim bridge itself was not
/// running (it wakes at least every resend_timeout / every step): the watchdog does not count it.
pub const STALL: Duration = Duration::from_millis(500);

/// Topic of the explicit resume command (std_msgs/msg/String; the data is logged as who/why).
pub const TEAM_RESUME: &str = coop_graph::topics::TEAM_RESUME;
/// Topic of the diagnostics of every node (diagnostic_msgs/msg/DiagnosticArray, 1 Hz).
pub const DIAGNOSTICS: &str = coop_graph::topics::DIAGNOSTICS;
/// What the watchdog watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// `/{arm}/joint_reference`.
    Arm(usize),
    /// `/{platform}/cmd_vel`.
    Platform(usize),
    /// `/object/desired_twist`.
    Trajectory,
}

/// One watched input.
#[derive(Debug, Clone)]
pub struct Source {
    pub kind: SourceKind,
    /// Node/topic name for the reason text, e.g. `arm2 (/arm2/joint_reference)`.
    pub label: String,
    /// Wall time of the last message (the watchdog's start if none yet).
    pub last: Instant,
    /// Step of the last message (-1: none).
    pub last_step: i64,
}

/// Last-arrival times of every input source.
#[derive(Debug, Clone)]
pub struct Watchdog {
    pub sources: Vec<Source>,
    pub bound: Duration,
}

impl Watchdog {
    pub fn new(arms: &[String], platforms: &[String], bound: Duration) -> Watchdog {
        let now = Instant::now();
        let mut sources = vec![];
        for (i, a) in arms.iter().enumerate() {
            sources.push(Source {
                kind: SourceKind::Arm(i),
                label: format!("{a} ({})", coop_graph::topics::joint_reference(a)),
                last: now,
                last_step: -1,
            });
        }
        for (j, p) in platforms.iter().enumerate() {
            sources.push(Source {
                kind: SourceKind::Platform(j),
                label: format!("{p} base coordinator ({})", coop_graph::topics::cmd_vel(p)),
                last: now,
                last_step: -1,
            });
        }
        sources.push(Source {
            kind: SourceKind::Trajectory,
            label: format!(
                "object_trajectory ({})",
                coop_graph::topics::OBJECT_DESIRED_TWIST
            ),
            last: now,
            last_step: -1,
        });
        Watchdog { sources, bound }
    }

    fn index(&self, kind: SourceKind) -> Option<usize> {
        self.sources.iter().position(|s| s.kind == kind)
    }

    /// A message of `kind` for `step` arrived now.
    pub fn heard(&mut self, kind: SourceKind, step: i64) {
        self.heard_at(kind, step, Instant::now());
    }

    pub fn heard_at(&mut self, kind: SourceKind, step: i64, now: Instant) {
        if let Some(i) = self.index(kind) {
            let s = &mut self.sources[i];
            s.last = now;
            s.last_step = s.last_step.max(step);
        }
    }

    /// Restarts every clock (e.g. at RUNNING or a resume: silence is counted from there).
    pub fn reset(&mut self, now: Instant) {
        for s in &mut self.sources {
            s.last = now;
        }
    }

    /// The supervisor itself did not run for `d` (starved by the OS: its inputs could not be heard): every
    /// silence is shortened by that much, so that a stalled machine is not taken for silent nodes.
    pub fn shift(&mut self, d: Duration, now: Instant) {
        for s in &mut self.sources {
            s.last = (s.last + d).min(now);
        }
    }

    /// Sources silent for longer than the bound at `now`, longest silent first: (index, silence).
    pub fn silent(&self, now: Instant) -> Vec<(usize, Duration)> {
        let mut v: Vec<(usize, Duration)> = self
            .sources
            .iter()
            .enumerate()
            .map(|(i, s)| (i, now.saturating_duration_since(s.last)))
            .filter(|(_, d)| *d > self.bound)
            .collect();
        v.sort_by_key(|b| std::cmp::Reverse(b.1));
        v
    }

    /// Whether any source is silent (allocation free: the per-step check).
    pub fn any_silent(&self, now: Instant) -> bool {
        self.sources
            .iter()
            .any(|s| now.saturating_duration_since(s.last) > self.bound)
    }

    /// The longest silence at step `k` (steps of `ts` s): wall seconds since the longest silent source
    /// was heard and the simulated seconds since its last step; None if no source is silent.
    pub fn longest_silence(&self, k: u64, ts: f64, now: Instant) -> Option<(f64, f64)> {
        self.silent(now).first().map(|&(i, d)| {
            let steps = (k as i64 - self.sources[i].last_step).max(0);
            (d.as_secs_f64(), steps as f64 * ts)
        })
    }

    /// The reason text for silent sources (None if none is silent).
    pub fn reason(&self, now: Instant) -> Option<(String, Vec<SourceKind>)> {
        if !self.any_silent(now) {
            return None;
        }
        let silent = self.silent(now);
        if silent.is_empty() {
            return None;
        }
        let parts: Vec<String> = silent
            .iter()
            .map(|(i, d)| {
                let s = &self.sources[*i];
                format!(
                    "{} silent for {:.3} s (last step {})",
                    s.label,
                    d.as_secs_f64(),
                    s.last_step
                )
            })
            .collect();
        Some((
            format!(
                "stale inputs (stale_stop_timeout {} s): {}",
                self.bound.as_secs_f64(),
                parts.join("; ")
            ),
            silent.iter().map(|(i, _)| self.sources[*i].kind).collect(),
        ))
    }
}

/// The arms among the sources `kinds` (those a stale stop flags as faulty).
pub fn arms_of(kinds: &[SourceKind]) -> Vec<usize> {
    kinds
        .iter()
        .filter_map(|s| match s {
            SourceKind::Arm(i) => Some(*i),
            _ => None,
        })
        .collect()
}

/// Internal wrench (24) of every arm from the true coupling wrenches at the true grasps (object axes).
#[derive(Debug, Clone)]
pub struct ForceMonitor {
    pub force_limit: f64,
    pub torque_limit: f64,
    /// Per arm: largest |f_int| and |mu_int| seen.
    pub peak_force: Vec<f64>,
    pub peak_torque: Vec<f64>,
    /// Step of the largest |f_int| of each arm.
    pub peak_force_step: Vec<u64>,
    /// Latest values, per arm.
    pub force: Vec<f64>,
    pub torque: Vec<f64>,
    /// |f_int| of each arm at the safe stop (the step that stopped the team), None before a stop.
    pub force_at_stop: Option<Vec<f64>>,
    /// Largest |f_int| of each arm after the safe stop (controlled stop and hold).
    pub peak_force_after_stop: Vec<f64>,
    rho: Vec<Vector3<f64>>,
    f: Vec<Vector6<f64>>,
    internal: Vec<Vector6<f64>>,
}

impl ForceMonitor {
    /// Limits <= 0 disable the check (the values are still computed for the summary).
    pub fn new(world: &World, force_limit: f64, torque_limit: f64) -> ForceMonitor {
        let n = world.num_arms();
        ForceMonitor {
            force_limit,
            torque_limit,
            peak_force: vec![0.0; n],
            peak_torque: vec![0.0; n],
            peak_force_step: vec![0; n],
            force: vec![0.0; n],
            torque: vec![0.0; n],
            force_at_stop: None,
            peak_force_after_stop: vec![0.0; n],
            rho: (0..n)
                .map(|i| world.true_grasp(i).rho)
                .collect::<Vec<Vector3<f64>>>(),
            f: vec![Vector6::zeros(); n],
            internal: vec![Vector6::zeros(); n],
        }
    }

    /// The team stopped at the step last checked: its forces are the forces at the stop (the first
    /// stop's; later stops of the run keep them).
    pub fn mark_stop(&mut self) {
        if self.force_at_stop.is_none() {
            self.force_at_stop = Some(self.force.clone());
        }
    }

    /// The arms whose latest |f_int| or |mu_int| exceeds its limit (after [`ForceMonitor::check`]).
    pub fn over_limit(&self) -> Vec<usize> {
        (0..self.force.len())
            .filter(|&i| {
                (self.force_limit > 0.0 && self.force[i] > self.force_limit)
                    || (self.torque_limit > 0.0 && self.torque[i] > self.torque_limit)
            })
            .collect()
    }

    /// Forgets the latest values (after a resume).
    pub fn reset_latest(&mut self) {
        self.force.iter_mut().for_each(|x| *x = 0.0);
        self.torque.iter_mut().for_each(|x| *x = 0.0);
    }

    /// Evaluates step `k` of the world. Allocation free; Some((arm, reason)) when a limit is exceeded.
    pub fn check(&mut self, world: &World, k: u64) -> Option<(usize, String)> {
        let n = self.rho.len();
        if n == 0 {
            return None;
        }
        let r_o = world.object_pose().rotation;
        for i in 0..n {
            let w = world.coupling_wrench_world(i);
            let f = r_o.inverse_transform_vector(&Vector3::new(w[0], w[1], w[2]));
            let mu = r_o.inverse_transform_vector(&Vector3::new(w[3], w[4], w[5]));
            self.f[i] = Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z);
        }
        if internal_wrench(&self.rho, &self.f, &mut self.internal).is_err() {
            return None;
        }
        let mut worst: Option<(usize, String)> = None;
        for (i, fi) in self.internal.iter().enumerate() {
            let fa = fi.fixed_rows::<3>(0).norm();
            let ta = fi.fixed_rows::<3>(3).norm();
            self.force[i] = fa;
            self.torque[i] = ta;
            if self.force_at_stop.is_some() {
                self.peak_force_after_stop[i] = self.peak_force_after_stop[i].max(fa);
            }
            if fa > self.peak_force[i] {
                self.peak_force[i] = fa;
                self.peak_force_step[i] = k;
            }
            self.peak_torque[i] = self.peak_torque[i].max(ta);
            if worst.is_none() {
                if self.force_limit > 0.0 && fa > self.force_limit {
                    worst = Some((
                        i,
                        format!(
                            "|f_int| = {fa:.2} N > internal_force_limit {} N",
                            self.force_limit
                        ),
                    ));
                } else if self.torque_limit > 0.0 && ta > self.torque_limit {
                    worst = Some((
                        i,
                        format!(
                            "|mu_int| = {ta:.3} N m > internal_torque_limit {} N m",
                            self.torque_limit
                        ),
                    ));
                }
            }
        }
        worst
    }
}

/// What the summary records about a fault stop.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultRecord {
    /// Reason of the (first) safe stop.
    pub reason: String,
    /// Step at which the team stopped.
    pub step: u64,
    /// Wall time from the last message of the silent source to the stop (silence faults), s.
    pub detect_wall_s: f64,
    /// Simulated time from the last step that source answered to the stop, s.
    pub detect_sim_s: f64,
    /// Arms flagged in arm_fault[].
    pub faulty_arms: Vec<String>,
    /// Resumes accepted / refused.
    pub resumes: u64,
    pub refused_resumes: Vec<String>,
    /// Largest platform speed |(vx, vy)| at the end of the hold, m/s.
    pub platform_speed_at_end: f64,
    /// Steps the world took while stopped (realtime).
    pub held_steps: u64,
    /// Step at which the controlled stop held the references (None: not yet, or never stopped).
    pub hold_step: Option<u64>,
    /// Times the sim bridge itself was not running for longer than STALL (not counted as silence).
    pub stalls: u64,
}

impl FaultRecord {
    pub fn to_json(&self, monitor: Option<&ForceMonitor>, arms: &[String]) -> serde_json::Value {
        let forces = monitor.map(|m| {
            arms.iter()
                .enumerate()
                .map(|(i, a)| {
                    serde_json::json!({
                        "arm": a,
                        "peak_internal_force": m.peak_force.get(i),
                        "peak_internal_force_step": m.peak_force_step.get(i),
                        "peak_internal_torque": m.peak_torque.get(i),
                        "last_internal_force": m.force.get(i),
                        "internal_force_at_stop": m.force_at_stop.as_ref().and_then(|f| f.get(i)),
                        "peak_internal_force_after_stop":
                            m.force_at_stop.as_ref().and(m.peak_force_after_stop.get(i)),
                    })
                })
                .collect::<Vec<_>>()
        });
        serde_json::json!({
            "stopped": !self.reason.is_empty(),
            "reason": self.reason,
            "step": self.step,
            "detect_wall_s": self.detect_wall_s,
            "detect_sim_s": self.detect_sim_s,
            "faulty_arms": self.faulty_arms,
            "resumes": self.resumes,
            "refused_resumes": self.refused_resumes,
            "platform_speed_at_end": self.platform_speed_at_end,
            "held_steps": self.held_steps,
            "hold_step": self.hold_step,
            "stalls": self.stalls,
            "internal_force_limit": monitor.map(|m| m.force_limit),
            "internal_torque_limit": monitor.map(|m| m.torque_limit),
            "internal_forces": forces,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_silent_source_is_named_first() {
        let arms = vec!["arm1".to_string(), "arm2".to_string()];
        let pl = vec!["platform1".to_string()];
        let t0 = Instant::now();
        let mut w = Watchdog::new(&arms, &pl, Duration::from_millis(500));
        w.reset(t0);
        let now = t0 + Duration::from_millis(2000);
        w.heard_at(SourceKind::Arm(0), 10, now);
        w.heard_at(SourceKind::Trajectory, 11, now);
        w.heard_at(SourceKind::Platform(0), 9, t0 + Duration::from_millis(1000));
        let (reason, kinds) = w.reason(now).expect("silent");
        assert_eq!(kinds, vec![SourceKind::Arm(1), SourceKind::Platform(0)]);
        assert!(
            reason.contains("arm2 (/arm2/joint_reference) silent for 2.000 s"),
            "{reason}"
        );
        assert!(reason.contains("platform1 base coordinator"), "{reason}");
        assert!(!reason.contains("arm1 ("), "{reason}");
        w.heard_at(SourceKind::Arm(1), 12, now);
        w.heard_at(SourceKind::Platform(0), 12, now);
        assert!(w.reason(now).is_none());
    }
}

//! The hardware's side of the safe stop, and the oracle the tests judge a stop by. The supervisor
//! (`coop_supervisor_node`) decides a stop from topics; the sim bridge follows its `/team/status`
//! ([`crate::stop`]) and knows the truth:
//!
//! - [`ForceMonitor`]: after every world step, the internal part (24) of the TRUE coupling wrenches at the
//!   TRUE grasps (object axes), per arm: the peak, the value at the stop and the peak after it (the summary's
//!   `fault.internal_forces`);
//! - [`FaultRecord`]: what the summary says about a stop (reason, step, the hold, the platforms at the end).
//!
//! The controlled stop (stop category 1): the object trajectory node decelerates the desired object motion
//! along its path to rest (`coop_control::controlled_stop`), every live arm's impedance law keeps running on
//! its live joint references (the compliance is what protects the object) and the base coordinators ramp
//! their cmd_vel down; a silent arm's last reference stands, and realtime, a platform whose cmd_vel is older
//! than `cmd_vel_timeout` gets zero (the hardware's command timeout, as ros2_control's mobile-base
//! controllers have). Once the desired twist is zero and every platform is at rest ([`REST_LINEAR_SPEED`],
//! [`REST_ANGULAR_SPEED`]), or [`MAX_STOP_TIME`] after the stop, every arm is held at its reference and the
//! platforms get zero velocity (realtime: the world keeps stepping so; lockstep: the world is frozen there,
//! simulated time does not advance; a lockstep step that cannot complete during the stop, a node silent,
//! holds there). A RUNNING status after the stop (the supervisor's resume) releases the hold; without one
//! within `fault_hold_time` (wall) of the hold the run ends with the fault (exit code 3).

use std::time::Duration;

use coop_control::team::internal_wrench;
use coop_world::World;
use nalgebra::{Vector3, Vector6};

/// A controlled stop holds the references once every platform moves slower than this (m/s) ...
pub const REST_LINEAR_SPEED: f64 = 0.005;
/// ... and turns slower than this (rad/s), with the desired object twist zero.
pub const REST_ANGULAR_SPEED: f64 = 0.01;
/// A controlled stop holds the references at the latest this long after the stop (simulated s), at
/// rest or not (the paper's figure eight stops in 0.10 s at the default 0.8 m/s^2).
pub const MAX_STOP_TIME: f64 = 3.0;

/// A gap between two turns of the sim bridge's loop longer than this means the sim bridge itself was not
/// running (it wakes at least every resend_timeout / every step): counted in the summary's `fault.stalls`.
pub const STALL: Duration = Duration::from_millis(500);

/// Topic of the diagnostics of every node (diagnostic_msgs/msg/DiagnosticArray, 1 Hz).
pub const DIAGNOSTICS: &str = coop_graph::topics::DIAGNOSTICS;
/// Internal wrench (24) of every arm from the true coupling wrenches at the true grasps (object axes): the
/// oracle (peaks, the value at the stop and the largest after it).
#[derive(Debug, Clone)]
pub struct ForceMonitor {
    /// Per arm: largest |f_int| and |mu_int| seen.
    pub peak_force: Vec<f64>,
    pub peak_torque: Vec<f64>,
    /// Step of the largest |f_int| of each arm.
    pub peak_force_step: Vec<u64>,
    /// Latest values, per arm.
    pub force: Vec<f64>,
    pub torque: Vec<f64>,
    /// |f_int| of each arm at the safe stop (the step the team was stopped at), None before a stop.
    pub force_at_stop: Option<Vec<f64>>,
    /// Largest |f_int| of each arm after the safe stop (controlled stop and hold).
    pub peak_force_after_stop: Vec<f64>,
    rho: Vec<Vector3<f64>>,
    f: Vec<Vector6<f64>>,
    internal: Vec<Vector6<f64>>,
}

impl ForceMonitor {
    pub fn new(world: &World) -> ForceMonitor {
        let n = world.num_arms();
        ForceMonitor {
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

    /// The team stopped at the step last measured: its forces are the forces at the stop (the first
    /// stop's; later stops of the run keep them).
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

    /// Measures step `k` of the world. Allocation free.
    pub fn measure(&mut self, world: &World, k: u64) {
        let n = self.rho.len();
        if n == 0 {
            return;
        }
        for i in 0..n {
            self.f[i] = world.coupling_wrench_object(i);
        }
        if internal_wrench(&self.rho, &self.f, &mut self.internal).is_err() {
            return;
        }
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
        }
    }
}

/// What the summary records about a fault stop.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultRecord {
    /// Reason of the (first) safe stop (the supervisor's STOPPED reason; its summary has the detection
    /// times).
    pub reason: String,
    /// Step at which the team stopped.
    pub step: u64,
    /// Arms flagged in arm_fault[].
    pub faulty_arms: Vec<String>,
    /// Resumes followed (RUNNING after the stop; the supervisor's summary has the refused ones).
    pub resumes: u64,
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
            "faulty_arms": self.faulty_arms,
            "resumes": self.resumes,
            "platform_speed_at_end": self.platform_speed_at_end,
            "held_steps": self.held_steps,
            "hold_step": self.hold_step,
            "stalls": self.stalls,
            "internal_forces": forces,
        })
    }
}

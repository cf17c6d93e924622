//! The hardware's side of the safe stop, and the oracle the tests judge a stop by. The supervisor
//! (`coop_supervisor_node`) decides a stop from topics; the sim bridge follows its `/team/status`
//! ([`crate::stop`]) and knows the truth:
//!
//! - [`crate::oracle::TrueInternalForces`]: after every world step, the internal part (24) of the TRUE
//!   coupling wrenches at the TRUE grasps (object axes), per arm: the peak, the value at the stop and the
//!   peak after it (the summary's `fault.internal_forces`);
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

use crate::oracle::TrueInternalForces;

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
    pub fn to_json(
        &self,
        oracle: Option<&TrueInternalForces>,
        arms: &[String],
    ) -> serde_json::Value {
        let forces = oracle.map(|o| o.fault_json(arms));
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

//! The world the sim-bridge runs: team of arms on platforms grasping one object.
//!
//! One `step` advances `Ts` (1 ms):
//! 1. platform commands enter their delay lines; every arm's computed-torque controller is evaluated once
//!    from the measured state (held over the step);
//! 2. `substeps` times, with `h = Ts / substeps` (symplectic Euler on the coupled system): arm joint
//!    velocities and the object's momenta are updated with the coupling wrenches of the current state, then
//!    positions; the kinematic platforms advance; kinematics and coupling wrenches are recomputed;
//! 3. the wrist sensors sample the coupling of the new state (sensor frame, with bias and noise).
//!
//! No allocation per step after construction (see the counting-allocator test).
//!
//! Two files: `setup.rs` builds the world from its config ([`World::new`]: validation, chain loading,
//! inverse kinematics onto the true grasps, settling), `step.rs` holds the step ([`World::step`]) and the
//! accessors read around it.

use nalgebra::{Vector3, Vector6};

use crate::arm::{Arm, JointReference};
use crate::config::WorldConfig;
use crate::object::RigidObject;
use crate::platform::OmniPlatform;

mod setup;
mod step;

/// The simulated world.
#[derive(Debug, Clone)]
pub struct World {
    config: WorldConfig,
    ts: f64,
    h: f64,
    gravity: Vector3<f64>,
    time: f64,
    steps: u64,
    object: RigidObject,
    platforms: Vec<OmniPlatform>,
    arms: Vec<Arm>,
    /// Net coupling wrench on the object (world axes, about its centre of mass).
    object_wrench: Vector6<f64>,
    /// External disturbance on the object (world axes: force at the centre of mass; torque).
    disturbance: Vector6<f64>,
    /// Scheduled external wrenches are applied (false while settling).
    schedule_on: bool,
    /// Hold references of the initial configuration (encoder coordinates).
    hold: Vec<JointReference>,
    zero_cmd: Vec<Vector3<f64>>,
}

fn finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

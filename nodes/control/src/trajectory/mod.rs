//! Object trajectory generators (section IV-B): the paper's figure eight, a straight line with
//! acceleration ramps (the issue-9 straight transport: 5 m at 0.1 m/s with 0.1 m/s^2 ramps), a
//! rest-to-rest waypoint path, a rotating arc (the object turns with its path, so grasp points are
//! observable) and a hold at rest (pushes on the object at rest), each giving pose, twist and acceleration
//! of the object at any time `t` (clamped to `[0, duration()]`), evaluated without allocation.
//!
//! Twists and accelerations are `(linear; angular)` of the object origin in **world** axes;
//! [`TrajectorySample::body_twist`] gives the object-frame twist `xdot_obj,d^o` that (5) needs.

//!
//! One generator a file: [`FigureEight`], [`StraightLine`], [`WaypointPath`], [`RotatingArc`], [`Hold`].

use nalgebra::{Isometry3, Vector3, Vector6};

mod figure_eight;
mod hold;
mod rotating_arc;
mod straight_line;
#[cfg(test)]
mod tests;
mod trapezoid;
mod waypoints;

pub use figure_eight::FigureEight;
pub use hold::Hold;
pub use rotating_arc::RotatingArc;
pub use straight_line::StraightLine;
pub use waypoints::WaypointPath;

/// Desired object motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySample {
    pub pose: Isometry3<f64>,
    /// World-axes twist of the object origin.
    pub twist: Vector6<f64>,
    /// World-axes acceleration (time derivative of `twist`).
    pub acceleration: Vector6<f64>,
}

impl TrajectorySample {
    /// Body twist `xdot_obj,d^o` (object axes) for (5).
    pub fn body_twist(&self) -> Vector6<f64> {
        let r = self.pose.rotation.inverse();
        let v = r * Vector3::new(self.twist[0], self.twist[1], self.twist[2]);
        let w = r * Vector3::new(self.twist[3], self.twist[4], self.twist[5]);
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }
}

/// An object trajectory.
pub trait Trajectory {
    fn sample(&self, t: f64) -> TrajectorySample;
    fn duration(&self) -> f64;
}

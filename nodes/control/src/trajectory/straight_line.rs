//! A straight line between two poses with a trapezoidal speed profile (the issue-9 straight transport),
//! and the straight-segment sample it shares with the waypoint path.

use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};

use super::trapezoid::{check_limits, Trapezoid};
use super::{Trajectory, TrajectorySample};
use crate::errors::ControlError;

/// Sample of a straight segment `p = p0 + s dp`, `R = R0 exp(s theta)` for a path parameter `s(t)`.
pub(super) fn segment(
    p0: &Isometry3<f64>,
    dp: &Vector3<f64>,
    theta_body: &Vector3<f64>,
    s: f64,
    sd: f64,
    sdd: f64,
) -> TrajectorySample {
    let rot = p0.rotation * UnitQuaternion::from_scaled_axis(theta_body * s);
    let w_axis = p0.rotation * theta_body; // world-axes axis * angle (invariant along the segment)
    let pos = p0.translation.vector + dp * s;
    let v = dp * sd;
    let w = w_axis * sd;
    let a = dp * sdd;
    let al = w_axis * sdd;
    TrajectorySample {
        pose: Isometry3::from_parts(pos.into(), rot),
        twist: Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z),
        acceleration: Vector6::new(a.x, a.y, a.z, al.x, al.y, al.z),
    }
}

/// Straight line between two poses (translation along the segment, rotation about the fixed axis of
/// `R0^T R1`) with a trapezoidal speed profile: constant acceleration ramps up to the cruise speed and
/// down to rest (triangular if the segment is too short to reach it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine {
    pub start: Isometry3<f64>,
    dp: Vector3<f64>,
    theta: Vector3<f64>,
    pub(super) profile: Trapezoid,
}

impl StraightLine {
    /// `v_max, a_max` bound the linear speed/acceleration, `w_max, alpha_max` the angular ones.
    pub fn new(
        start: Isometry3<f64>,
        goal: Isometry3<f64>,
        v_max: f64,
        a_max: f64,
        w_max: f64,
        alpha_max: f64,
    ) -> Result<Self, ControlError> {
        check_limits(
            "straight line",
            [
                ("v_max", v_max),
                ("a_max", a_max),
                ("w_max", w_max),
                ("alpha_max", alpha_max),
            ],
        )?;
        let dp = goal.translation.vector - start.translation.vector;
        let theta = (start.rotation.inverse() * goal.rotation).scaled_axis();
        let (l, a) = (dp.norm(), theta.norm());
        if l < 1e-12 && a < 1e-12 {
            return Ok(StraightLine {
                start,
                dp,
                theta,
                profile: Trapezoid::default(),
            });
        }
        let sd_max = (v_max / l.max(1e-300)).min(w_max / a.max(1e-300));
        let sdd_max = (a_max / l.max(1e-300)).min(alpha_max / a.max(1e-300));
        Ok(StraightLine {
            start,
            dp,
            theta,
            profile: Trapezoid::new(sd_max, sdd_max),
        })
    }
    fn s(&self, t: f64) -> (f64, f64, f64) {
        if self.profile.t_total <= 0.0 {
            return (1.0, 0.0, 0.0);
        }
        self.profile.s(t)
    }
}

impl Trajectory for StraightLine {
    fn duration(&self) -> f64 {
        self.profile.t_total
    }
    fn sample(&self, t: f64) -> TrajectorySample {
        let (s, sd, sdd) = self.s(t);
        segment(&self.start, &self.dp, &self.theta, s, sd, sdd)
    }
}

/// One waypoint segment: start pose, translation, body rotation vector, start time, duration.
pub(super) type Segment = (Isometry3<f64>, Vector3<f64>, Vector3<f64>, f64, f64);

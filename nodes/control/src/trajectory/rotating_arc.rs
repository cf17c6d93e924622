//! A rotating arc: the object turns about a vertical axis with its path (issue 9: grasp points
//! observable), timed by a trapezoidal profile.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};

use super::trapezoid::{check_limits, Trapezoid};
use super::{Trajectory, TrajectorySample};
use crate::errors::ControlError;

/// A rotating arc: the object turns by `angle` about the vertical (world z) axis through a centre
/// `radius` to its left (`angle > 0`, counter-clockwise seen from above) or right (`angle < 0`) in its
/// start frame, keeping its pose fixed relative to the turning radius, like a carried table taken round a
/// corner; `radius = 0` turns it in place. `p(t) = c + R_z(theta(t)) (p0 - c)`, `R(t) = R_z(theta(t)) R0`,
/// twist `(omega x (p - c); omega)` with `omega = theta_dot z`; `theta(t)` has a trapezoidal profile
/// bounded by `w_max`, `alpha_max` (and by `v_max`, `a_max` at the object origin when `radius > 0`).
/// The body rotation makes the grasp points observable: a grasp point error `delta rho` commands the
/// wrong velocity `omega x delta rho` to its arm (issue 9, grasp-point estimation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatingArc {
    pub start: Isometry3<f64>,
    pub centre: Vector3<f64>,
    pub angle: f64,
    profile: Trapezoid,
}

impl RotatingArc {
    pub fn new(
        start: Isometry3<f64>,
        radius: f64,
        angle: f64,
        v_max: f64,
        a_max: f64,
        w_max: f64,
        alpha_max: f64,
    ) -> Result<Self, ControlError> {
        let bad = |reason: String| ControlError::InvalidTrajectory { reason };
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(bad(format!(
                "rotating arc: radius must be >= 0, got {radius}"
            )));
        }
        if !(angle.is_finite() && angle.abs() > 1e-9 && angle.abs() <= 2.0 * TAU) {
            return Err(bad(format!(
                "rotating arc: angle must be non-zero and at most 4 pi in size, got {angle}"
            )));
        }
        check_limits(
            "rotating arc",
            [
                ("v_max", v_max),
                ("a_max", a_max),
                ("w_max", w_max),
                ("alpha_max", alpha_max),
            ],
        )?;
        // the centre lies along the start frame's horizontal left (y) axis, on the turning side
        let left = start.rotation * Vector3::y();
        let left = Vector3::new(left.x, left.y, 0.0);
        if radius > 0.0 && left.norm() < 1e-6 {
            return Err(bad(
                "rotating arc: the start frame's y axis is vertical; no horizontal turning side"
                    .into(),
            ));
        }
        let side = if radius > 0.0 {
            left.normalize() * radius * angle.signum()
        } else {
            Vector3::zeros()
        };
        let centre = start.translation.vector + side;
        let a = angle.abs();
        let (w, al) = if radius > 0.0 {
            (w_max.min(v_max / radius), alpha_max.min(a_max / radius))
        } else {
            (w_max, alpha_max)
        };
        Ok(RotatingArc {
            start,
            centre,
            angle,
            profile: Trapezoid::new(w / a, al / a),
        })
    }
}

impl Trajectory for RotatingArc {
    fn duration(&self) -> f64 {
        self.profile.t_total
    }
    fn sample(&self, t: f64) -> TrajectorySample {
        let (s, sd, sdd) = self.profile.s(t);
        let (th, w, al) = (self.angle * s, self.angle * sd, self.angle * sdd);
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), th);
        let r = rz * (self.start.translation.vector - self.centre);
        let z = Vector3::z();
        let omega = z * w;
        let v = omega.cross(&r);
        let a = (z * al).cross(&r) + omega.cross(&v);
        TrajectorySample {
            pose: Isometry3::from_parts((self.centre + r).into(), rz * self.start.rotation),
            twist: Vector6::new(v.x, v.y, v.z, 0.0, 0.0, w),
            acceleration: Vector6::new(a.x, a.y, a.z, 0.0, 0.0, al),
        }
    }
}

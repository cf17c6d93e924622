//! Object trajectory generators (section IV-B): the paper's figure eight, a straight line with
//! acceleration ramps (the issue-9 straight transport: 5 m at 0.1 m/s with 0.1 m/s^2 ramps), a
//! rest-to-rest waypoint path, a rotating arc (the object turns with its path, so grasp points are
//! observable) and a hold at rest (pushes on the object at rest), each giving pose, twist and acceleration
//! of the object at any time `t` (clamped to `[0, duration()]`), evaluated without allocation.
//!
//! Twists and accelerations are `(linear; angular)` of the object origin in **world** axes;
//! [`TrajectorySample::body_twist`] gives the object-frame twist `xdot_obj,d^o` that (5) needs.

use crate::errors::ControlError;
use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};
#[cfg(test)]
use std::f64::consts::FRAC_PI_2;
use std::f64::consts::{PI, TAU};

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

/// The paper's figure eight: pure translation in the x-y plane of the start frame, two circles of
/// diameter `d` tangent at the start point, each traversed in `period` seconds: first the upper loop
/// (`y > 0`, counter-clockwise), then the lower loop (`y < 0`, clockwise), so the velocity is continuous
/// at the crossing (the acceleration flips there: the curvature changes sign). `v_max = d/2 * 2 pi / T`
/// (0.0785 m/s for the paper's `d = 0.5 m`, `T = 20 s`), largest displacement `2 d = 1.0 m`.
///
/// Smooth start and stop: the phase rate is ramped up over `ramp` seconds with a smoothstep
/// (`3 s^2 - 2 s^3`) and down symmetrically, so velocity **and** acceleration are zero at both ends. The
/// peak speed stays `v_max`; each ramp loses half its length in phase, so the total duration is
/// `2 T + ramp` (41 s for the default 1 s ramp) and every event happens `ramp/2` later than in the
/// unramped 40 s figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureEight {
    pub start: Isometry3<f64>,
    pub diameter: f64,
    pub period: f64,
    pub ramp: f64,
}

fn smoothstep(s: f64) -> (f64, f64) {
    (3.0 * s * s - 2.0 * s * s * s, 6.0 * s - 6.0 * s * s)
}

impl FigureEight {
    pub fn new(
        start: Isometry3<f64>,
        diameter: f64,
        period: f64,
        ramp: f64,
    ) -> Result<Self, ControlError> {
        if !(diameter.is_finite() && diameter > 0.0) {
            return Err(ControlError::InvalidTrajectory {
                reason: format!("figure eight: diameter must be > 0, got {diameter}"),
            });
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(ControlError::InvalidTrajectory {
                reason: format!("figure eight: period must be > 0, got {period}"),
            });
        }
        if !(ramp.is_finite() && (0.0..=period).contains(&ramp)) {
            return Err(ControlError::InvalidTrajectory {
                reason: format!("figure eight: ramp must be in [0, period], got {ramp}"),
            });
        }
        Ok(FigureEight {
            start,
            diameter,
            period,
            ramp,
        })
    }
    /// Section IV-B from the origin: `d = 0.5 m`, `T = 20 s`, 1 s ramps.
    pub fn paper() -> Self {
        FigureEight {
            start: Isometry3::identity(),
            diameter: 0.5,
            period: 20.0,
            ramp: 1.0,
        }
    }
    /// Peak speed `v_max = d/2 * 2 pi / T`.
    pub fn v_max(&self) -> f64 {
        0.5 * self.diameter * TAU / self.period
    }
    /// Phase `phi in [0, 4 pi]` and its first two derivatives.
    pub fn phase(&self, t: f64) -> (f64, f64, f64) {
        let om = TAU / self.period;
        let dur = self.duration();
        let t = t.clamp(0.0, dur);
        let tr = self.ramp;
        let ramp_phase = |tau: f64| om * tr * (tau * tau * tau - 0.5 * tau * tau * tau * tau);
        if tr > 0.0 && t < tr {
            let tau = t / tr;
            let (s, ds) = smoothstep(tau);
            (ramp_phase(tau), om * s, om * ds / tr)
        } else if tr > 0.0 && t > dur - tr {
            let tau = (dur - t) / tr;
            let (s, ds) = smoothstep(tau);
            (2.0 * TAU - ramp_phase(tau), om * s, -om * ds / tr)
        } else {
            (om * tr * 0.5 + om * (t - tr), om, 0.0)
        }
    }
}

impl Trajectory for FigureEight {
    fn duration(&self) -> f64 {
        2.0 * self.period + self.ramp
    }
    fn sample(&self, t: f64) -> TrajectorySample {
        let (phi, dphi, ddphi) = self.phase(t);
        let r = 0.5 * self.diameter;
        let (p, dp, ddp) = if phi < TAU {
            let (s, c) = phi.sin_cos();
            (
                Vector3::new(r * s, r * (1.0 - c), 0.0),
                Vector3::new(r * c, r * s, 0.0),
                Vector3::new(-r * s, r * c, 0.0),
            )
        } else {
            let (s, c) = (phi - TAU).sin_cos();
            (
                Vector3::new(r * s, -r * (1.0 - c), 0.0),
                Vector3::new(r * c, -r * s, 0.0),
                Vector3::new(-r * s, -r * c, 0.0),
            )
        };
        let rot = self.start.rotation;
        let pos = self.start.translation.vector + rot * p;
        let v = rot * (dp * dphi);
        let a = rot * (ddp * dphi * dphi + dp * ddphi);
        TrajectorySample {
            pose: Isometry3::from_parts(pos.into(), rot),
            twist: Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0),
            acceleration: Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
        }
    }
}

/// Sample of a straight segment `p = p0 + s dp`, `R = R0 exp(s theta)` for a path parameter `s(t)`.
fn segment(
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
    sd_max: f64,
    sdd_max: f64,
    t_acc: f64,
    t_total: f64,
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
        for (n, x) in [
            ("v_max", v_max),
            ("a_max", a_max),
            ("w_max", w_max),
            ("alpha_max", alpha_max),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(ControlError::InvalidTrajectory {
                    reason: format!("straight line: {n} must be > 0, got {x}"),
                });
            }
        }
        let dp = goal.translation.vector - start.translation.vector;
        let theta = (start.rotation.inverse() * goal.rotation).scaled_axis();
        let (l, a) = (dp.norm(), theta.norm());
        if l < 1e-12 && a < 1e-12 {
            return Ok(StraightLine {
                start,
                dp,
                theta,
                sd_max: 0.0,
                sdd_max: 0.0,
                t_acc: 0.0,
                t_total: 0.0,
            });
        }
        let sd_max = (v_max / l.max(1e-300)).min(w_max / a.max(1e-300));
        let sdd_max = (a_max / l.max(1e-300)).min(alpha_max / a.max(1e-300));
        let (sd_max, t_acc, t_total) = if sd_max * sd_max / sdd_max >= 1.0 {
            let t_acc = (1.0 / sdd_max).sqrt();
            (sdd_max * t_acc, t_acc, 2.0 * t_acc)
        } else {
            let t_acc = sd_max / sdd_max;
            (sd_max, t_acc, 1.0 / sd_max + t_acc)
        };
        Ok(StraightLine {
            start,
            dp,
            theta,
            sd_max,
            sdd_max,
            t_acc,
            t_total,
        })
    }
    fn s(&self, t: f64) -> (f64, f64, f64) {
        if self.t_total <= 0.0 {
            return (1.0, 0.0, 0.0);
        }
        let t = t.clamp(0.0, self.t_total);
        let (a, ta, tt) = (self.sdd_max, self.t_acc, self.t_total);
        if t < ta {
            (0.5 * a * t * t, a * t, a)
        } else if t > tt - ta {
            let u = tt - t;
            (1.0 - 0.5 * a * u * u, a * u, if t < tt { -a } else { 0.0 })
        } else {
            (0.5 * a * ta * ta + self.sd_max * (t - ta), self.sd_max, 0.0)
        }
    }
}

impl Trajectory for StraightLine {
    fn duration(&self) -> f64 {
        self.t_total
    }
    fn sample(&self, t: f64) -> TrajectorySample {
        let (s, sd, sdd) = self.s(t);
        segment(&self.start, &self.dp, &self.theta, s, sd, sdd)
    }
}

/// One waypoint segment: start pose, translation, body rotation vector, start time, duration.
type Segment = (Isometry3<f64>, Vector3<f64>, Vector3<f64>, f64, f64);

/// Rest-to-rest path through waypoints (non-periodic transport): each segment is a straight line in
/// pose (as [`StraightLine`]) timed by the quintic `10 s^3 - 15 s^4 + 6 s^5`, so velocity and
/// acceleration are continuous and zero at every waypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointPath {
    segs: Vec<Segment>,
    end: Isometry3<f64>,
    total: f64,
}

impl WaypointPath {
    /// `waypoints[k] = (pose, duration of the segment that ends there)`, starting from `start`.
    pub fn new(
        start: Isometry3<f64>,
        waypoints: &[(Isometry3<f64>, f64)],
    ) -> Result<Self, ControlError> {
        let mut segs = Vec::with_capacity(waypoints.len());
        let mut prev = start;
        let mut t0 = 0.0;
        for (k, (p, d)) in waypoints.iter().enumerate() {
            if !(d.is_finite() && *d > 0.0) {
                return Err(ControlError::InvalidTrajectory {
                    reason: format!("waypoint {k}: segment duration must be > 0, got {d}"),
                });
            }
            let dp = p.translation.vector - prev.translation.vector;
            let th = (prev.rotation.inverse() * p.rotation).scaled_axis();
            if th.norm() > PI - 1e-6 {
                return Err(ControlError::InvalidTrajectory { reason: format!("waypoint {k}: rotation of {:.3} rad from the previous pose is ambiguous (>= pi)", th.norm()) });
            }
            segs.push((prev, dp, th, t0, *d));
            t0 += d;
            prev = *p;
        }
        Ok(WaypointPath {
            segs,
            end: prev,
            total: t0,
        })
    }
}

impl Trajectory for WaypointPath {
    fn duration(&self) -> f64 {
        self.total
    }
    fn sample(&self, t: f64) -> TrajectorySample {
        let t = t.clamp(0.0, self.total);
        for (p0, dp, th, t0, d) in &self.segs {
            if t <= t0 + d {
                let u = (t - t0) / d;
                let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
                let sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / d;
                let sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (d * d);
                return segment(p0, dp, th, s, sd, sdd);
            }
        }
        TrajectorySample {
            pose: self.end,
            twist: Vector6::zeros(),
            acceleration: Vector6::zeros(),
        }
    }
}

/// Trapezoidal profile of a path parameter `s` from 0 to 1: constant acceleration `sdd_max` up to
/// `sd_max`, cruise, and down to rest (triangular when 1 is too short to reach the cruise rate).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trapezoid {
    sd_max: f64,
    sdd_max: f64,
    t_acc: f64,
    t_total: f64,
}

impl Trapezoid {
    fn new(sd_max: f64, sdd_max: f64) -> Self {
        if sd_max * sd_max / sdd_max >= 1.0 {
            let t_acc = (1.0 / sdd_max).sqrt();
            Trapezoid {
                sd_max: sdd_max * t_acc,
                sdd_max,
                t_acc,
                t_total: 2.0 * t_acc,
            }
        } else {
            let t_acc = sd_max / sdd_max;
            Trapezoid {
                sd_max,
                sdd_max,
                t_acc,
                t_total: 1.0 / sd_max + t_acc,
            }
        }
    }
    fn s(&self, t: f64) -> (f64, f64, f64) {
        let t = t.clamp(0.0, self.t_total);
        let (a, ta, tt) = (self.sdd_max, self.t_acc, self.t_total);
        if t < ta {
            (0.5 * a * t * t, a * t, a)
        } else if t > tt - ta {
            let u = tt - t;
            (1.0 - 0.5 * a * u * u, a * u, if t < tt { -a } else { 0.0 })
        } else {
            (0.5 * a * ta * ta + self.sd_max * (t - ta), self.sd_max, 0.0)
        }
    }
}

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
        for (n, x) in [
            ("v_max", v_max),
            ("a_max", a_max),
            ("w_max", w_max),
            ("alpha_max", alpha_max),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(bad(format!("rotating arc: {n} must be > 0, got {x}")));
            }
        }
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

/// The object held at rest at `pose` for `duration` seconds (pushes on the object at rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    pub pose: Isometry3<f64>,
    pub duration: f64,
}

impl Hold {
    pub fn new(pose: Isometry3<f64>, duration: f64) -> Result<Self, ControlError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(ControlError::InvalidTrajectory {
                reason: format!("hold: duration must be >= 0, got {duration}"),
            });
        }
        Ok(Hold { pose, duration })
    }
}

impl Trajectory for Hold {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, _t: f64) -> TrajectorySample {
        TrajectorySample {
            pose: self.pose,
            twist: Vector6::zeros(),
            acceleration: Vector6::zeros(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_derivatives<T: Trajectory>(tr: &T, skip: &[f64]) {
        let h = 1e-5;
        let n = 2000;
        for k in 1..n {
            let t = tr.duration() * k as f64 / n as f64;
            if skip.iter().any(|s| (t - s).abs() < 1e-3) {
                continue;
            }
            let a = tr.sample(t - h);
            let b = tr.sample(t + h);
            let c = tr.sample(t);
            let v = (b.pose.translation.vector - a.pose.translation.vector) / (2.0 * h);
            let w = (b.pose.rotation * a.pose.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!(
                (v - c.twist.fixed_rows::<3>(0)).norm() < 1e-7,
                "t={t}: v {v} vs {}",
                c.twist
            );
            assert!((w - c.twist.fixed_rows::<3>(3)).norm() < 1e-7, "t={t}");
            let acc = (b.twist - a.twist) / (2.0 * h);
            assert!(
                (acc - c.acceleration).norm() < 1e-5,
                "t={t}: {acc} vs {}",
                c.acceleration
            );
        }
    }

    #[test]
    fn figure_eight_matches_paper() {
        let f = FigureEight::paper();
        assert!((f.duration() - 41.0).abs() < 1e-12);
        assert!((f.v_max() - 0.0785).abs() < 1e-4);
        let mut vmax: f64 = 0.0;
        let (mut ymin, mut ymax, mut xmin, mut xmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 0..=41000 {
            let s = f.sample(k as f64 * 0.001);
            vmax = vmax.max(s.twist.norm());
            let p = s.pose.translation.vector;
            ymin = ymin.min(p.y);
            ymax = ymax.max(p.y);
            xmin = xmin.min(p.x);
            xmax = xmax.max(p.x);
            assert!(s.pose.rotation.angle() < 1e-15);
        }
        assert!((vmax - f.v_max()).abs() < 1e-9);
        assert!(
            (ymax - 0.5).abs() < 1e-6
                && (ymin + 0.5).abs() < 1e-6
                && (xmax - 0.25).abs() < 1e-6
                && (xmin + 0.25).abs() < 1e-6
        );
        // upper loop first: y > 0 during the first half
        assert!(f.sample(10.5).pose.translation.y > 0.49);
        assert!(f.sample(30.5).pose.translation.y < -0.49);
        // starts and ends at rest at the origin, zero acceleration at both ends
        for t in [0.0, 41.0] {
            let s = f.sample(t);
            assert!(
                s.pose.translation.vector.norm() < 1e-12
                    && s.twist.norm() < 1e-15
                    && s.acceleration.norm() < 1e-15,
                "{t}"
            );
        }
        check_derivatives(&f, &[20.5]);
        // velocity continuous at the crossing, acceleration flips
        let a = f.sample(20.5 - 1e-9);
        let b = f.sample(20.5 + 1e-9);
        assert!((a.twist - b.twist).norm() < 1e-9);
        assert!((a.acceleration[1] + b.acceleration[1]).abs() < 1e-9 && a.acceleration[1] > 0.0);
    }

    #[test]
    fn figure_eight_without_ramp_is_40s() {
        let f = FigureEight::new(Isometry3::identity(), 0.5, 20.0, 0.0).unwrap();
        assert_eq!(f.duration(), 40.0);
        let s = f.sample(5.0);
        assert!((s.pose.translation.vector - Vector3::new(0.25, 0.25, 0.0)).norm() < 1e-12);
        assert!(FigureEight::new(Isometry3::identity(), -1.0, 20.0, 0.0).is_err());
        assert!(FigureEight::new(Isometry3::identity(), 0.5, 20.0, 30.0).is_err());
    }

    #[test]
    fn straight_line_profile() {
        let a = Isometry3::identity();
        let b = Isometry3::from_parts(
            Vector3::new(1.0, 0.5, 0.0).into(),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.8),
        );
        let l = StraightLine::new(a, b, 0.2, 0.1, 0.3, 0.2).unwrap();
        let end = l.sample(l.duration());
        assert!((end.pose.translation.vector - b.translation.vector).norm() < 1e-12);
        assert!(end.pose.rotation.angle_to(&b.rotation) < 1e-12);
        let mut vmax: f64 = 0.0;
        for k in 0..=1000 {
            let s = l.sample(l.duration() * k as f64 / 1000.0);
            vmax = vmax.max(s.twist.fixed_rows::<3>(0).norm());
            assert!(s.twist.fixed_rows::<3>(3).norm() <= 0.3 + 1e-12);
        }
        assert!((vmax - 0.2).abs() < 1e-9);
        let ta = l.t_acc;
        check_derivatives(&l, &[ta, l.duration() - ta]);
        // triangular profile for a short move
        let c = Isometry3::translation(0.01, 0.0, 0.0);
        let s = StraightLine::new(a, c, 0.2, 0.1, 0.3, 0.2).unwrap();
        assert!((s.duration() - 2.0 * (0.01f64 / 0.1).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn waypoint_path_is_smooth_and_rests_at_waypoints() {
        let w = [
            (Isometry3::translation(1.0, 0.0, 0.0), 5.0),
            (
                Isometry3::from_parts(
                    Vector3::new(1.0, 1.0, 0.2).into(),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 1.0),
                ),
                4.0,
            ),
            (Isometry3::translation(3.0, 1.0, 0.0), 6.0),
        ];
        let p = WaypointPath::new(Isometry3::identity(), &w).unwrap();
        assert_eq!(p.duration(), 15.0);
        for t in [5.0, 9.0, 15.0] {
            assert!(p.sample(t).twist.norm() < 1e-12);
        }
        assert!(
            (p.sample(9.0).pose.translation.vector - Vector3::new(1.0, 1.0, 0.2)).norm() < 1e-12
        );
        check_derivatives(&p, &[]);
        assert!(WaypointPath::new(Isometry3::identity(), &[(Isometry3::identity(), 0.0)]).is_err());
    }

    #[test]
    fn issue9_straight_transport_5m() {
        // 5 m at 0.1 m/s with 0.1 m/s^2 ramps: 1 s up (0.05 m), 49 s cruise (4.9 m), 1 s down: 51 s
        let a = Isometry3::translation(0.0, 0.0, 0.9);
        let b = Isometry3::translation(5.0, 0.0, 0.9);
        let l = StraightLine::new(a, b, 0.1, 0.1, 1.0, 1.0).unwrap();
        assert!((l.duration() - 51.0).abs() < 1e-9, "{}", l.duration());
        assert!((l.sample(25.0).twist[0] - 0.1).abs() < 1e-12);
        assert!((l.sample(0.5).acceleration[0] - 0.1).abs() < 1e-12);
        assert!((l.sample(51.0).pose.translation.x - 5.0).abs() < 1e-12);
    }

    #[test]
    fn rotating_arc_turns_about_its_centre() {
        let start = Isometry3::translation(0.0, 0.0, 0.9);
        let arc = RotatingArc::new(start, 0.5, FRAC_PI_2, 0.05, 0.05, 0.1, 0.1).unwrap();
        // centre on the left (+y) for a positive turn; radius-limited rates: w = 0.1, alpha = 0.1
        assert!((arc.centre - Vector3::new(0.0, 0.5, 0.9)).norm() < 1e-12);
        let end = arc.sample(arc.duration());
        assert!((end.pose.translation.vector - Vector3::new(0.5, 0.5, 0.9)).norm() < 1e-12);
        assert!((end.pose.rotation.angle() - FRAC_PI_2).abs() < 1e-12);
        // trapezoid in theta: 1 s ramps at 0.1 rad/s^2, cruise 0.1 rad/s
        assert!((arc.duration() - (FRAC_PI_2 / 0.1 + 1.0)).abs() < 1e-9);
        let mid = arc.sample(0.5 * arc.duration());
        assert!((mid.twist[5] - 0.1).abs() < 1e-12);
        assert!((mid.twist.fixed_rows::<3>(0).norm() - 0.05).abs() < 1e-12);
        // every sample keeps its distance to the centre and its pose relative to the radius
        for k in 0..=100 {
            let s = arc.sample(arc.duration() * k as f64 / 100.0);
            let r = s.pose.translation.vector - arc.centre;
            assert!((r.norm() - 0.5).abs() < 1e-12);
            let radial_in_body = s.pose.rotation.inverse() * r;
            assert!((radial_in_body - Vector3::new(0.0, -0.5, 0.0)).norm() < 1e-12);
        }
        check_derivatives(&arc, &[1.0, arc.duration() - 1.0]);
        // a right turn has its centre on the right; in place: no translation
        let right = RotatingArc::new(start, 0.5, -1.0, 0.05, 0.05, 0.1, 0.1).unwrap();
        assert!((right.centre - Vector3::new(0.0, -0.5, 0.9)).norm() < 1e-12);
        let spin = RotatingArc::new(start, 0.0, 1.0, 0.05, 0.05, 0.2, 0.1).unwrap();
        let s = spin.sample(3.0);
        assert!((s.pose.translation.vector - start.translation.vector).norm() < 1e-15);
        assert!(s.twist[5] > 0.0);
        check_derivatives(&spin, &[2.0, spin.duration() - 2.0]);
        assert!(RotatingArc::new(start, -1.0, 1.0, 0.1, 0.1, 0.1, 0.1).is_err());
        assert!(RotatingArc::new(start, 1.0, 0.0, 0.1, 0.1, 0.1, 0.1).is_err());
        assert!(RotatingArc::new(start, 1.0, 1.0, 0.1, 0.0, 0.1, 0.1).is_err());
    }

    #[test]
    fn hold_stays_at_rest() {
        let p = Isometry3::translation(0.0, 0.0, 0.9);
        let h = Hold::new(p, 8.0).unwrap();
        assert_eq!(h.duration(), 8.0);
        let s = h.sample(3.0);
        assert_eq!(s.pose, p);
        assert_eq!(s.twist, Vector6::zeros());
        assert!(Hold::new(p, -1.0).is_err());
    }

    #[test]
    fn body_twist_rotates_into_object_frame() {
        let s = TrajectorySample {
            pose: Isometry3::from_parts(
                Vector3::zeros().into(),
                UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            ),
            twist: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            acceleration: Vector6::zeros(),
        };
        let b = s.body_twist();
        assert!((b - Vector6::new(0.0, -1.0, 0.0, 0.0, 0.0, 1.0)).norm() < 1e-12);
    }
}

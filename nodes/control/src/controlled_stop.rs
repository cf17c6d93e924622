//! A controlled stop of the desired object motion (a robot controller's "stop category 1": decelerate
//! under control, then hold), by time scaling of the trajectory being followed.
//!
//! From the stop at path time `tau0` the path time advances at a rate `r(t) = 1 - t/T` that falls linearly
//! from 1 to 0 over the stop duration `T`, so the object keeps to its planned path and comes to rest on it:
//!
//! `tau(t) = tau0 + t - t^2 / (2 T)`, `xdot_d(t) = r(t) xdot(tau)`, `xddot_d(t) = r^2 xddot(tau) - xdot(tau) / T`
//!
//! for `0 <= t < T`, then the pose `x(tau0 + T/2)` at rest. `T` is the shortest time for which the stop's own
//! deceleration `|xdot(tau0)| / T` stays within the linear and angular bounds; the path's own
//! acceleration (scaled by `r^2 <= 1`) adds to it. A path at rest (or ended) stops at once (`T = 0`).

use crate::errors::ControlError;
use crate::trajectory::{Trajectory, TrajectorySample};
use nalgebra::Vector6;

/// Default deceleration bound of a controlled stop for the object origin and the platforms, m/s^2, from
/// the requirement that every cmd_vel is zero within ros2_control's 0.5 s mobile-base command timeout of a
/// node's death: the silence is detected after 0.3 s in realtime (`coop_lockstep::liveness`), so the ramp
/// must end within 0.2 s less the transport and scheduling delays (20-100 ms measured on the 2-core VM):
/// 0.8 m/s^2 stops the paper's figure eight (0.0785 m/s) in 0.10 s over 4 mm (0.4 m/s^2 took 0.20 s and
/// left no margin: 0.50-0.62 s measured). It is 80 % of the platforms' acceleration limit
/// (`coop_world::PlatformDynamics::max_linear_acceleration`, 1.0 m/s^2; with the figure eight's own
/// 0.025 m/s^2 of centripetal acceleration the bases still follow without saturating), and the object
/// decelerates with the platforms, so the arms' impedance sees only the 2.6 N of the object's own
/// inertia. A design choice from that requirement, not a measured value.
pub const DEFAULT_LINEAR_DECELERATION: f64 = 0.8;
/// Default deceleration bound of a controlled stop for rotations, rad/s^2 (twice the linear bound:
/// a 0.5 m lever turns 0.4 m/s^2 of it into the same tangential deceleration; 80 % of the platforms'
/// `max_angular_acceleration`, 2.0 rad/s^2). A design choice.
pub const DEFAULT_ANGULAR_DECELERATION: f64 = 1.6;

/// The shortest time that brings a linear speed (m/s) and an angular speed (rad/s) to rest at once,
/// each within its deceleration bound: `max(v / a_lin, w / a_ang)`.
///
/// ```
/// assert_eq!(coop_control::controlled_stop::stop_duration(0.1, 0.1, 0.2, 0.4), 0.5);
/// ```
pub fn stop_duration(linear_speed: f64, angular_speed: f64, max_lin: f64, max_ang: f64) -> f64 {
    (linear_speed.abs() / max_lin).max(angular_speed.abs() / max_ang)
}

/// The rate `r(t) = 1 - t/T` of a stop of duration `T`, `t` seconds after it began: 1 before, 0 after.
///
/// ```
/// use coop_control::controlled_stop::stop_rate;
/// assert_eq!(stop_rate(0.25, 0.5), 0.5);
/// assert_eq!(stop_rate(1.0, 0.5), 0.0);
/// assert_eq!(stop_rate(0.0, 0.0), 0.0);
/// ```
pub fn stop_rate(t: f64, duration: f64) -> f64 {
    if t < 0.0 {
        1.0
    } else if t >= duration {
        0.0
    } else {
        1.0 - t / duration
    }
}

/// The time scaling of one controlled stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlledStop {
    /// Path time at the stop, s.
    pub tau0: f64,
    /// Stop duration `T`, s (0: at rest at once).
    pub duration: f64,
}

impl ControlledStop {
    /// The stop of `traj` at path time `tau0` within the deceleration bounds (m/s^2 for the object origin,
    /// rad/s^2 for its rotation; both > 0).
    ///
    /// ```
    /// use coop_control::controlled_stop::ControlledStop;
    /// use coop_control::trajectory::{StraightLine, Trajectory};
    /// use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    /// let a = Isometry3::identity();
    /// let b = Isometry3::from_parts(Translation3::new(10.0, 0.0, 0.0), UnitQuaternion::identity());
    /// let line = StraightLine::new(a, b, 0.1, 0.1, 1.0, 1.0).unwrap();
    /// // cruising at 0.1 m/s at t = 5 s: a 0.2 m/s^2 stop takes 0.5 s and 0.025 m
    /// let stop = ControlledStop::new(&line, 5.0, 0.2, 0.4).unwrap();
    /// assert!((stop.duration - 0.5).abs() < 1e-9);
    /// let rest = stop.sample(&line, 10.0);
    /// let at = line.sample(5.0).pose.translation.vector.x;
    /// assert!((rest.pose.translation.vector.x - at - 0.025).abs() < 1e-9);
    /// assert_eq!(rest.twist, nalgebra::Vector6::zeros());
    /// ```
    pub fn new(
        traj: &dyn Trajectory,
        tau0: f64,
        max_linear_deceleration: f64,
        max_angular_deceleration: f64,
    ) -> Result<ControlledStop, ControlError> {
        for (name, x) in [
            ("max_linear_deceleration", max_linear_deceleration),
            ("max_angular_deceleration", max_angular_deceleration),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(ControlError::InvalidParameter {
                    name: name.into(),
                    reason: format!("must be a finite number > 0, got {x}"),
                });
            }
        }
        if !tau0.is_finite() {
            return Err(ControlError::InvalidParameter {
                name: "tau0".into(),
                reason: format!("must be finite, got {tau0}"),
            });
        }
        let duration = if tau0 >= traj.duration() {
            0.0
        } else {
            let v = traj.sample(tau0).twist;
            stop_duration(
                v.fixed_rows::<3>(0).norm(),
                v.fixed_rows::<3>(3).norm(),
                max_linear_deceleration,
                max_angular_deceleration,
            )
        };
        Ok(ControlledStop { tau0, duration })
    }

    /// Path time and path-time rate `(tau, r)` at `t` seconds after the stop (`t < 0`: not stopped yet).
    pub fn path_time(&self, t: f64) -> (f64, f64) {
        let r = stop_rate(t, self.duration);
        if t <= 0.0 {
            (self.tau0 + t, r)
        } else if t >= self.duration {
            (self.tau0 + 0.5 * self.duration, r)
        } else {
            (self.tau0 + t - 0.5 * t * t / self.duration, r)
        }
    }

    /// True once the motion is at rest (`t >= T`).
    pub fn at_rest(&self, t: f64) -> bool {
        t >= self.duration
    }

    /// The desired motion `t` seconds after the stop: the path's pose at `tau(t)`, its twist scaled by
    /// `r(t)`, its acceleration `r^2 xddot(tau) - xdot(tau) / T` (zero twist and acceleration at rest).
    pub fn sample(&self, traj: &dyn Trajectory, t: f64) -> TrajectorySample {
        let (tau, r) = self.path_time(t);
        let s = traj.sample(tau);
        if t <= 0.0 {
            return s;
        }
        if self.at_rest(t) {
            return TrajectorySample {
                pose: s.pose,
                twist: Vector6::zeros(),
                acceleration: Vector6::zeros(),
            };
        }
        TrajectorySample {
            pose: s.pose,
            twist: s.twist * r,
            acceleration: s.acceleration * (r * r) - s.twist / self.duration,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{FigureEight, StraightLine};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    fn line() -> StraightLine {
        let b = Isometry3::from_parts(
            Translation3::new(10.0, 0.0, 0.0),
            UnitQuaternion::identity(),
        );
        StraightLine::new(Isometry3::identity(), b, 0.1, 0.1, 1.0, 1.0).unwrap()
    }

    #[test]
    fn a_cruising_line_stops_in_v_over_a_and_v_t_over_two() {
        let l = line();
        let s = ControlledStop::new(&l, 20.0, 0.05, 1.0).unwrap();
        assert!((s.duration - 2.0).abs() < 1e-9);
        let x0 = l.sample(20.0).pose.translation.vector.x;
        // closed form: constant deceleration v/T from v: distance v T / 2
        for &t in &[0.5, 1.0, 1.5] {
            let q = s.sample(&l, t);
            let expect = x0 + 0.1 * t - 0.5 * 0.05 * t * t;
            assert!(
                (q.pose.translation.vector.x - expect).abs() < 1e-9,
                "t = {t}"
            );
            assert!((q.twist[0] - (0.1 - 0.05 * t)).abs() < 1e-9);
            assert!((q.acceleration[0] + 0.05).abs() < 1e-9);
        }
        let rest = s.sample(&l, 2.0);
        assert!((rest.pose.translation.vector.x - x0 - 0.1).abs() < 1e-9);
        assert_eq!(rest.twist, Vector6::zeros());
        assert_eq!(s.sample(&l, 100.0).pose, rest.pose);
    }

    #[test]
    fn the_stop_is_continuous_at_its_start_and_its_speed_never_grows() {
        let f = FigureEight::new(Isometry3::identity(), 0.5, 20.0, 1.0).unwrap();
        let s = ControlledStop::new(&f, 12.3, 0.2, 0.4).unwrap();
        let before = f.sample(12.3);
        let after = s.sample(&f, 1e-9);
        assert!((before.pose.translation.vector - after.pose.translation.vector).norm() < 1e-9);
        assert!((before.twist - after.twist).norm() < 1e-6);
        let mut last = f64::INFINITY;
        let n = 200;
        for i in 1..=n {
            let t = s.duration * i as f64 / n as f64;
            let v = s.sample(&f, t).twist.fixed_rows::<3>(0).norm();
            assert!(v <= last + 1e-12, "speed grew at t = {t}");
            last = v;
        }
        assert_eq!(last, 0.0);
        // the stop's deceleration: within the bound plus the path's own (centripetal) acceleration
        let a_path = (2.0 * std::f64::consts::PI / 20.0).powi(2) * 0.25;
        for i in 0..n {
            let t = s.duration * i as f64 / n as f64;
            let a = s.sample(&f, t).acceleration.fixed_rows::<3>(0).norm();
            assert!(a <= 0.2 + a_path + 1e-9, "|a| = {a} at t = {t}");
        }
    }

    #[test]
    fn a_path_at_rest_or_ended_holds_at_once_and_bad_bounds_are_refused() {
        let l = line();
        let s = ControlledStop::new(&l, 0.0, 0.2, 0.4).unwrap();
        assert_eq!(s.duration, 0.0);
        assert!(s.at_rest(0.0));
        let end = ControlledStop::new(&l, 1e3, 0.2, 0.4).unwrap();
        assert_eq!(end.duration, 0.0);
        assert_eq!(end.sample(&l, 1.0).twist, Vector6::zeros());
        assert!(ControlledStop::new(&l, 1.0, 0.0, 0.4).is_err());
        assert!(ControlledStop::new(&l, 1.0, 0.2, f64::NAN).is_err());
    }
}

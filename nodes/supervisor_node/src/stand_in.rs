//! The supervisor's stand-in for a silent base coordinator (realtime, during a stop).
//!
//! A base coordinator that dies (or stalls) leaves its platform running on the last cmd_vel it sent until
//! the hardware's own command timeout (ros2_control's mobile-base controllers: 0.5 s), while the team's
//! other platforms ramp down under their coordinators' controlled stop: the platforms part, and the
//! rigidly held object between them is pulled (a killed coordinator of the paper's team: 2.3-7.9 N at the
//! stop, 10.5-13.4 N after it). So once the team is STOPPED, the supervisor stands in for every
//! coordinator silent for the silence bound whose last cmd_vel was not zero, and publishes what that
//! coordinator's controlled stop would have: on the platform's cmd_vel, that last velocity brought
//! linearly to zero (`coop_control::controlled_stop`, by wall time, every [`STAND_IN_PERIOD`]), then zero,
//! until a resume; on its `ee_compensation`, the compensation (33) of that velocity
//! (`coop_control::base::ee_compensation`), while every arm of the team is heard (beside a dead arm, which
//! its hardware holds, the live partner must hold too).
//!
//! The ramp lasts as long as the object's own stop (from the last desired object twist, within the same
//! bounds), or longer if the platform's velocity needs it: the platform carries its arms' grasps and comes
//! to rest where the object does. The compensation brings the platform's arms, held on their stale
//! compensation since 0.1 s after the coordinator died, back to their impedance law for the stop. Measured
//! (the paper's team, realtime, true |f_int| after the stop over its value at the stop): cmd_vel over the
//! platform's own ramp time, up to +2.0 N; over the object's stop time, up to +1.4 N (+2.8 N once on a
//! slow machine); with the compensation too, +0.005 to +0.26 N.
//!
//! A second publisher on those topics, as `twist_mux` is on a real base; the coordinator's own cmd_vel
//! samples are ignored from then on (a coordinator back from a stall ramps down by itself too: both go to
//! zero).

use std::time::{Duration, Instant};

use coop_control::controlled_stop::{stop_duration, stop_rate};

/// The stand-in publishes this often (as a coordinator's wall-clock ramp does).
pub const STAND_IN_PERIOD: Duration = Duration::from_millis(10);

/// A platform velocity as its cmd_vel carries it: (v_x, v_y, omega_z) in the platform frame.
pub type PlatformVelocity = [f64; 3];

/// One platform's stand-in ramp: the velocity `u0` at `since`, falling linearly to zero in `duration` s.
#[derive(Debug, Clone, PartialEq)]
pub struct StandInRamp {
    pub u0: PlatformVelocity,
    pub duration: f64,
    pub since: Instant,
}

impl StandInRamp {
    /// The ramp from `u0` within the deceleration bounds (m/s^2, rad/s^2), and no shorter than
    /// `at_least` s (the object's own stop).
    ///
    /// ```
    /// use std::time::{Duration, Instant};
    /// use coop_supervisor_node::stand_in::StandInRamp;
    /// let t0 = Instant::now();
    /// let r = StandInRamp::begin([0.08, 0.0, 0.0], (0.8, 1.6), 0.0, t0);
    /// assert!((r.duration - 0.1).abs() < 1e-12);
    /// let half = r.velocity(t0 + Duration::from_millis(50));
    /// assert!((half[0] - 0.04).abs() < 1e-9);
    /// assert_eq!(r.velocity(t0 + Duration::from_millis(100)), [0.0; 3]);
    /// ```
    pub fn begin(
        u0: PlatformVelocity,
        deceleration: (f64, f64),
        at_least: f64,
        since: Instant,
    ) -> StandInRamp {
        let linear = u0[0].hypot(u0[1]);
        StandInRamp {
            u0,
            duration: stop_duration(linear, u0[2], deceleration.0, deceleration.1).max(at_least),
            since,
        }
    }

    /// The velocity at `now`.
    pub fn velocity(&self, now: Instant) -> PlatformVelocity {
        let r = stop_rate(
            now.saturating_duration_since(self.since).as_secs_f64(),
            self.duration,
        );
        self.u0.map(|u| u * r)
    }
}

/// Every platform's last coordinator cmd_vel and its stand-in ramp, if any.
#[derive(Debug, Clone)]
pub struct StandIns {
    /// Each platform's newest cmd_vel from its coordinator: (step, velocity); None before the first, and
    /// again after a resume ended a stand-in.
    pub last: Vec<Option<(i64, PlatformVelocity)>>,
    /// Each platform's stand-in, while it stands in.
    pub ramps: Vec<Option<StandInRamp>>,
    deceleration: (f64, f64),
    /// The newest desired object twist's linear and angular speed (m/s, rad/s).
    object_speed: (f64, f64),
    next_publish: Instant,
}

impl StandIns {
    /// No stand-in yet for `platforms` platforms; ramps within `deceleration` (m/s^2, rad/s^2).
    pub fn new(platforms: usize, deceleration: (f64, f64), now: Instant) -> StandIns {
        StandIns {
            last: vec![None; platforms],
            ramps: vec![None; platforms],
            deceleration,
            object_speed: (0.0, 0.0),
            next_publish: now,
        }
    }

    /// A desired object twist (5) arrived: its linear and angular speed, m/s and rad/s (the object's
    /// stop lasts `stop_duration` of them).
    pub fn desired_object_speed(&mut self, linear: f64, angular: f64) {
        self.object_speed = (linear, angular);
    }

    /// A cmd_vel of platform `j` of step `step` arrived: its coordinator's (true: it counts as the
    /// coordinator heard), or one while the stand-in publishes (false: the stand-in's own, or a
    /// coordinator back from a stall, ignored).
    pub fn heard(&mut self, j: usize, step: i64, u: PlatformVelocity) -> bool {
        if self.ramps.get(j).is_none_or(|r| r.is_some()) {
            return false;
        }
        if self.last[j].is_none_or(|(s, _)| step >= s) {
            self.last[j] = Some((step, u));
        }
        true
    }

    /// Stands in for platform `j` from `now` if it does not yet and its coordinator's last cmd_vel moved
    /// the platform; the ramp begun, or None.
    pub fn begin(&mut self, j: usize, now: Instant) -> Option<&StandInRamp> {
        if self.ramps.get(j)?.is_some() {
            return None;
        }
        let (_, u0) = self.last[j]?;
        if u0 == [0.0; 3] {
            return None;
        }
        let (v, w) = self.object_speed;
        let object_stop = stop_duration(v, w, self.deceleration.0, self.deceleration.1);
        self.ramps[j] = Some(StandInRamp::begin(u0, self.deceleration, object_stop, now));
        self.next_publish = now;
        self.ramps[j].as_ref()
    }

    /// Whether the stand-ins publish at `now` (some stands in and [`STAND_IN_PERIOD`] has passed); the
    /// next time is then set.
    pub fn due(&mut self, now: Instant) -> bool {
        if self.ramps.iter().all(Option::is_none) || now < self.next_publish {
            return false;
        }
        self.next_publish = now + STAND_IN_PERIOD;
        true
    }

    /// The step a stand-in cmd_vel of platform `j` is stamped with at hardware step `hw_step`: never
    /// before the coordinator's last (the hardware takes a platform's cmd_vel in step order).
    pub fn stamp_step(&self, j: usize, hw_step: i64) -> i64 {
        self.last[j].map_or(hw_step, |(s, _)| s.max(hw_step))
    }

    /// A resume: every stand-in ends, and a coordinator must be heard again before it is stood in for
    /// (a dead one's last velocity is history by then); true if one stood in.
    pub fn end(&mut self) -> bool {
        let any = self.ramps.iter().any(Option::is_some);
        for (r, l) in self.ramps.iter_mut().zip(&mut self.last) {
            if r.take().is_some() {
                *l = None;
            }
        }
        any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_platform_is_stood_in_for_only_if_its_last_cmd_vel_moved_it() {
        let t0 = Instant::now();
        let mut s = StandIns::new(2, (0.8, 1.6), t0);
        assert!(s.begin(0, t0).is_none(), "nothing heard");
        assert!(s.heard(0, 10, [0.0; 3]));
        assert!(s.begin(0, t0).is_none(), "at rest");
        assert!(s.heard(1, 10, [0.05, 0.0, 0.02]));
        assert!(
            s.heard(1, 9, [0.5, 0.0, 0.0]),
            "an older step still counts as heard"
        );
        assert_eq!(
            s.last[1],
            Some((10, [0.05, 0.0, 0.02])),
            "but is not the last"
        );
        let r = s.begin(1, t0).cloned().expect("stands in");
        assert_eq!(r.u0, [0.05, 0.0, 0.02]);
        assert!((r.duration - 0.0625).abs() < 1e-12, "0.05 m/s at 0.8 m/s^2");
        assert!(s.begin(1, t0).is_none(), "once");
        assert!(
            !s.heard(1, 11, [0.05, 0.0, 0.02]),
            "its own samples are not the coordinator's"
        );
        assert_eq!(s.stamp_step(1, 8), 10);
        assert_eq!(s.stamp_step(1, 12), 12);
    }

    #[test]
    fn the_ramp_lasts_as_long_as_the_objects_stop_or_longer_if_the_platform_needs_it() {
        let t0 = Instant::now();
        let mut s = StandIns::new(1, (0.8, 1.6), t0);
        s.heard(0, 1, [0.064, 0.0, 0.0]);
        // the object at 0.0704 m/s and 0.1568 rad/s: its stop takes 0.098 s (rotation bound)
        s.desired_object_speed(0.0704, 0.1568);
        let r = s.begin(0, t0).cloned().unwrap();
        assert!((r.duration - 0.098).abs() < 1e-12, "{}", r.duration);
        // a platform faster than the object stops within its own bound
        let mut s = StandIns::new(1, (0.8, 1.6), t0);
        s.heard(0, 1, [0.16, 0.0, 0.0]);
        s.desired_object_speed(0.0704, 0.0);
        assert!((s.begin(0, t0).unwrap().duration - 0.2).abs() < 1e-12);
    }

    #[test]
    fn it_publishes_every_period_while_it_stands_in_and_a_resume_ends_it() {
        let t0 = Instant::now();
        let mut s = StandIns::new(1, (0.8, 1.6), t0);
        assert!(!s.due(t0), "nobody stood in for");
        s.heard(0, 3, [0.08, 0.0, 0.0]);
        s.begin(0, t0);
        assert!(s.due(t0));
        assert!(!s.due(t0 + Duration::from_millis(5)));
        assert!(s.due(t0 + STAND_IN_PERIOD));
        let r = s.ramps[0].clone().unwrap();
        assert_eq!(r.velocity(t0 + Duration::from_secs(1)), [0.0; 3]);
        assert!(s.end());
        assert!(!s.end());
        assert_eq!(
            s.last[0], None,
            "a dead coordinator's last velocity is not ramped from again"
        );
        assert!(s.begin(0, t0).is_none());
        assert!(
            s.heard(0, 20, [0.01, 0.0, 0.0]),
            "after the resume the coordinator counts again"
        );
    }
}

//! The start/hold/stop logic of the desired motion: a pure function of the step and the start time
//! `t_s` (tested without DDS).

use coop_control::controlled_stop::ControlledStop;
use coop_control::trajectory::{Trajectory, TrajectorySample};
use coop_lockstep::StepClock;
use nalgebra::{Isometry3, Vector6};

/// What the node publishes for a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Desired {
    pub pose: Isometry3<f64>,
    /// Body twist (object frame).
    pub twist: Vector6<f64>,
}

/// Start/hold logic, a pure function of the steps (tested without DDS).
pub struct Schedule {
    traj: Box<dyn Trajectory + Send>,
    start_pose: Isometry3<f64>,
    clock: StepClock,
    /// Start time t_s (ns) once RUNNING was seen.
    pub start_ns: Option<i64>,
    /// Deceleration bounds of a controlled stop: object origin (m/s^2), rotation (rad/s^2).
    stop_deceleration: (f64, f64),
    /// The controlled stop after a HOLDING/STOPPED status (after the start): its first step and its
    /// time scaling of the path.
    pub stopped_from: Option<(i64, ControlledStop)>,
}

impl Schedule {
    /// The schedule of `traj` on steps of `ts_ns` nanoseconds; a stop decelerates the object within
    /// `stop_deceleration` (m/s^2, rad/s^2; both > 0).
    pub fn new(
        traj: Box<dyn Trajectory + Send>,
        ts_ns: i64,
        stop_deceleration: (f64, f64),
    ) -> Self {
        let start_pose = traj.sample(0.0).pose;
        Schedule {
            traj,
            start_pose,
            clock: StepClock::from_nanos(ts_ns),
            start_ns: None,
            stop_deceleration,
            stopped_from: None,
        }
    }

    /// Path time of step k (s after t_s; None before the start).
    fn path_time(&self, k: i64) -> Option<f64> {
        let tk = k as i128 * self.clock.ts_ns() as i128;
        let ts = self.start_ns? as i128;
        (tk >= ts).then(|| (tk - ts) as f64 * 1e-9)
    }

    /// A controlled stop from step `from` on (after the start; a second stop keeps the first). The
    /// motion of step `from` is the path's; from there the object decelerates along its path to rest
    /// ([`ControlledStop`]). Err: the deceleration bounds are not > 0.
    pub fn stop_from(&mut self, from: i64) -> Result<(), coop_control::ControlError> {
        if self.stopped_from.is_some() {
            return Ok(());
        }
        let Some(tau0) = self.path_time(from) else {
            return Ok(());
        };
        let (lin, ang) = self.stop_deceleration;
        let stop = ControlledStop::new(self.traj.as_ref(), tau0, lin, ang)?;
        self.stopped_from = Some((from, stop));
        Ok(())
    }
    /// The step clock (step <-> stamp).
    pub fn clock(&self) -> &StepClock {
        &self.clock
    }
    pub fn duration(&self) -> f64 {
        self.traj.duration()
    }
    /// Desired motion of step k.
    pub fn desired(&self, k: i64) -> Desired {
        if let Some((k0, stop)) = self.stopped_from {
            if k >= k0 {
                let t = (k - k0) as f64 * self.clock.ts_ns() as f64 * 1e-9;
                let s = stop.sample(self.traj.as_ref(), t);
                return Desired {
                    pose: s.pose,
                    twist: s.body_twist(),
                };
            }
        }
        match self.path_time(k) {
            Some(t) => {
                let s: TrajectorySample = self.traj.sample(t);
                let twist = if t >= self.traj.duration() {
                    Vector6::zeros()
                } else {
                    s.body_twist()
                };
                Desired {
                    pose: s.pose,
                    twist,
                }
            }
            None => Desired {
                pose: self.start_pose,
                twist: Vector6::zeros(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_control::trajectory::FigureEight;
    use nalgebra::Vector3;

    #[test]
    fn schedule_holds_then_follows_then_holds() {
        let f = FigureEight::new(Isometry3::translation(1.0, 2.0, 0.5), 0.5, 20.0, 1.0).unwrap();
        let mut s = Schedule::new(Box::new(f), 1_000_000, (0.2, 0.4));
        let d = s.desired(100);
        assert_eq!(d.twist, Vector6::zeros());
        assert!((d.pose.translation.vector - Vector3::new(1.0, 2.0, 0.5)).norm() < 1e-12);
        s.start_ns = Some(50_000_000); // t_s = 0.05 s = step 50
        assert_eq!(s.desired(49).twist, Vector6::zeros());
        // 10 s after the start: mid-loop, speed v_max
        let d = s.desired(50 + 10_000);
        assert!(
            (d.twist.fixed_rows::<3>(0).norm() - f.v_max()).abs() < 1e-9,
            "{}",
            d.twist
        );
        assert!(
            (d.pose.translation.vector - f.sample(10.0).pose.translation.vector).norm() < 1e-12
        );
        // after 41 s: the final pose (the start point), zero twist
        let d = s.desired(50 + 45_000);
        assert_eq!(d.twist, Vector6::zeros());
        assert!((d.pose.translation.vector - Vector3::new(1.0, 2.0, 0.5)).norm() < 1e-9);
        // a controlled stop from step 3000 (t = 2.95 s): the motion of step 3000 is the path's, then
        // it decelerates at 0.2 m/s^2 along the path and rests on it
        let path = s.desired(3000);
        s.stop_from(3000).unwrap();
        assert!((s.desired(3000).twist - path.twist).norm() < 1e-12);
        let (_, stop) = s.stopped_from.unwrap();
        let v0 = path.twist.fixed_rows::<3>(0).norm();
        assert!((stop.duration - v0 / 0.2).abs() < 1e-9, "{stop:?}");
        let rest = s.desired(5000);
        assert_eq!(rest.twist, Vector6::zeros());
        let on_path = f.sample(2.95 + 0.5 * stop.duration).pose.translation.vector;
        assert!((rest.pose.translation.vector - on_path).norm() < 1e-9);
        assert!(s.desired(3100).twist.norm() < path.twist.norm());
    }
}

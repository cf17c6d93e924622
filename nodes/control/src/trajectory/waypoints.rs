//! A rest-to-rest path through waypoints, quintic-timed straight segments.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Vector6};

use super::straight_line::{segment, Segment};
use super::{Trajectory, TrajectorySample};
use crate::errors::ControlError;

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

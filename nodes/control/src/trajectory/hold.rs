//! The object held at rest (pushes on the object at rest).

use nalgebra::{Isometry3, Vector6};

use super::{Trajectory, TrajectorySample};
use crate::errors::ControlError;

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

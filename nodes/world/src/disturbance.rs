//! A schedule of external wrenches on the object: pushes, a hand on the load, a payload set down.
//!
//! Each [`ExternalWrench`] is a wrench in world axes (force at the object's centre of mass; torque) applied
//! from `start` for `duration` seconds of world time (the clock after settling, i.e. the sim time), switched
//! on and off with a smoothstep over `ramp` seconds (0: a step). Pushes may overlap: their wrenches add.
//! The schedule is config data ([`crate::WorldConfig::external_wrenches`]); it is not applied while the
//! world settles, and an empty schedule leaves every step bit-identical to a world without one.

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::errors::WorldError;

/// One scheduled external wrench on the object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExternalWrench {
    /// World time at which the wrench starts to rise, s.
    pub start: f64,
    /// Time from `start` until it starts to fall, s (the full value is held `duration - ramp`).
    pub duration: f64,
    /// Rise and fall time (smoothstep), s. The fall starts at `start + duration` and ends `ramp` later.
    #[serde(default)]
    pub ramp: f64,
    /// (force; torque) in world axes, force at the centre of mass, N and N m.
    pub wrench: [f64; 6],
}

fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

impl ExternalWrench {
    /// Scale in `[0, 1]` of the wrench at world time `t`.
    pub fn scale(&self, t: f64) -> f64 {
        let (t0, t1) = (self.start, self.start + self.duration);
        if t < t0 || t > t1 + self.ramp {
            return 0.0;
        }
        if self.ramp <= 0.0 {
            return if t < t1 { 1.0 } else { 0.0 };
        }
        smooth((t - t0) / self.ramp).min(1.0 - smooth((t - t1) / self.ramp))
    }

    /// Checks the numbers (`what` names the entry in errors).
    pub fn validate(&self, what: &str) -> Result<(), WorldError> {
        let ok = self.start.is_finite()
            && self.duration.is_finite()
            && self.duration >= 0.0
            && self.ramp.is_finite()
            && self.ramp >= 0.0
            && self.wrench.iter().all(|x| x.is_finite());
        if ok {
            Ok(())
        } else {
            Err(WorldError::Config(format!(
                "{what}: start, duration >= 0, ramp >= 0 and the 6 wrench values must be finite, got {self:?}"
            )))
        }
    }
}

/// Sum of the scheduled wrenches at world time `t` (allocation free).
pub fn scheduled_wrench(schedule: &[ExternalWrench], t: f64) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for e in schedule {
        let s = e.scale(t);
        if s > 0.0 {
            w += Vector6::from(e.wrench) * s;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_push_rises_holds_and_falls_smoothly() {
        let p = ExternalWrench {
            start: 1.0,
            duration: 2.0,
            ramp: 0.5,
            wrench: [20.0, 0.0, 0.0, 0.0, 0.0, 30.0],
        };
        assert_eq!(p.scale(0.99), 0.0);
        assert_eq!(p.scale(1.0), 0.0);
        assert!((p.scale(1.25) - 0.5).abs() < 1e-12);
        assert_eq!(p.scale(1.5), 1.0);
        assert_eq!(p.scale(2.9), 1.0);
        assert!((p.scale(3.25) - 0.5).abs() < 1e-12);
        assert_eq!(p.scale(3.5), 0.0);
        assert_eq!(p.scale(4.0), 0.0);
        let w = scheduled_wrench(&[p, p], 2.0);
        assert_eq!(w, Vector6::new(40.0, 0.0, 0.0, 0.0, 0.0, 60.0));
        assert_eq!(scheduled_wrench(&[], 2.0), Vector6::zeros());
    }

    #[test]
    fn a_step_push_without_ramp() {
        let p = ExternalWrench {
            start: 0.5,
            duration: 1.0,
            ramp: 0.0,
            wrench: [0.0, 0.0, -100.0, 0.0, 0.0, 0.0],
        };
        assert_eq!(p.scale(0.4), 0.0);
        assert_eq!(p.scale(0.5), 1.0);
        assert_eq!(p.scale(1.49), 1.0);
        assert_eq!(p.scale(1.5), 0.0);
    }

    #[test]
    fn bad_entries_are_refused_with_their_name() {
        let p = ExternalWrench {
            start: 0.0,
            duration: -1.0,
            ramp: 0.0,
            wrench: [0.0; 6],
        };
        let e = p.validate("external_wrenches[3]").unwrap_err().to_string();
        assert!(e.contains("external_wrenches[3]"), "{e}");
        let mut q = p;
        q.duration = 1.0;
        q.wrench[2] = f64::NAN;
        assert!(q.validate("x").is_err());
    }
}

//! The trapezoidal profile of a path parameter that the straight line and the rotating arc are timed by.

use crate::errors::ControlError;

/// The speed and acceleration limits a trapezoid-timed generator takes (`v_max`, `a_max`, `w_max`,
/// `alpha_max`) must each be finite and > 0; `generator` names it in the refusal.
pub(super) fn check_limits(generator: &str, limits: [(&str, f64); 4]) -> Result<(), ControlError> {
    match limits.iter().find(|(_, x)| !(x.is_finite() && *x > 0.0)) {
        Some((n, x)) => Err(ControlError::InvalidTrajectory {
            reason: format!("{generator}: {n} must be > 0, got {x}"),
        }),
        None => Ok(()),
    }
}

/// Trapezoidal profile of a path parameter `s` from 0 to 1: constant acceleration `sdd_max` up to
/// `sd_max`, cruise, and down to rest (triangular when 1 is too short to reach the cruise rate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Trapezoid {
    sd_max: f64,
    sdd_max: f64,
    pub(super) t_acc: f64,
    pub(super) t_total: f64,
}

impl Trapezoid {
    /// The profile for the rate bound `sd_max` and the acceleration bound `sdd_max`.
    pub(super) fn new(sd_max: f64, sdd_max: f64) -> Self {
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
    /// `(s, s_dot, s_ddot)` at `t` (clamped to the profile).
    pub(super) fn s(&self, t: f64) -> (f64, f64, f64) {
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

/// No motion: the profile of a path of zero length (duration 0).
impl Default for Trapezoid {
    fn default() -> Self {
        Trapezoid {
            sd_max: 0.0,
            sdd_max: 0.0,
            t_acc: 0.0,
            t_total: 0.0,
        }
    }
}

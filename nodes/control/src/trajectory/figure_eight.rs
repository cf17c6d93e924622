//! The paper's figure eight (section IV-B).

use std::f64::consts::TAU;

use nalgebra::{Isometry3, Vector3, Vector6};

use super::{Trajectory, TrajectorySample};
use crate::errors::ControlError;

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

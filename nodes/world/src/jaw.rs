//! Jaw closing: the paper's "initial tension when closing the gripper jaw" (section IV-B, the cause it names
//! for the offset of `f4`).
//!
//! A Schunk PG70 closes its two jaws symmetrically about its own centre line. Its arm brings the open jaws
//! around the frame's handhold and is measured there ("identified using a ruler"); the handhold sits off the
//! jaws' centre by some misalignment `m` along the closing axis (end-effector y). Closing pulls the handhold
//! to the centre. The object is held by the grippers already closed, so the closing gripper is pulled by `m`
//! instead, away from the pose its controller measured and commands: from then on the arm holds the object
//! `m` away from where its grasp estimate says, a kinematic mismatch that the team's impedances (28) turn
//! into a constant internal force (about `3/4 K m` on the closing arm of four with equal stiffness `K`). A
//! constant squeeze between jaw and handhold (`ArmConfig::grip_closing_wrench`) cannot do this: it is
//! internal to gripper and object and barely reaches the wrist.
//!
//! Model, per arm `i` with a seeded standard normal draw `n` (stream `JAW_STREAM + i`):
//!
//! `m = clamp(misalignment_sigma * n, -free_play, free_play)`, `rho* += R(eta*) (0, m, 0)`,
//!
//! on top of the seating ([`crate::seating`]): the true grasp moves by `m` along the closing axis while the
//! controller keeps its measured grasp. [`JawClosing::misalignment`] is a pure function of the seed and the
//! arm, as the seating is, so the world and the analysis compute the same true grasps. It persists: nothing
//! in the impedance scheme integrates a position mismatch away.

use serde::{Deserialize, Serialize};

use crate::errors::WorldError;
use crate::rng::NoiseRng;

/// First noise stream of the jaw draws (arm `i` uses `JAW_STREAM + i`; the seating uses 1000 + i).
pub const JAW_STREAM: u64 = 1100;

/// How a gripper's closing jaws move its true grasp (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JawClosing {
    /// Standard deviation of the handhold's offset from the open jaws' centre line when they close, m.
    pub misalignment_sigma: f64,
    /// Largest offset the open jaws admit (their opening beyond the handhold, per side), m: the draw is
    /// clamped to it.
    pub free_play: f64,
}

impl JawClosing {
    /// Checks both values are finite and >= 0; the error names `what.field`.
    pub fn validate(&self, what: &str) -> Result<(), WorldError> {
        for (name, v) in [
            ("misalignment_sigma", self.misalignment_sigma),
            ("free_play", self.free_play),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(WorldError::Config(format!(
                    "{what}.jaw.{name} must be finite and >= 0, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// The misalignment `m` (m, along end-effector y) that closing moves arm `arm`'s true grasp by, for the
    /// world's `seed`.
    ///
    /// ```
    /// use coop_world::jaw::JawClosing;
    /// let pg70 = JawClosing { misalignment_sigma: 2e-3, free_play: 5e-3 };
    /// let m = pg70.misalignment(1, 3);
    /// assert!(m != 0.0 && m.abs() <= 5e-3);
    /// assert_eq!(m, pg70.misalignment(1, 3)); // same seed and arm, same closing
    /// assert_ne!(m, pg70.misalignment(2, 3)); // another seed, another closing
    /// let centred = JawClosing { misalignment_sigma: 0.0, free_play: 5e-3 };
    /// assert_eq!(centred.misalignment(1, 3), 0.0);
    /// ```
    pub fn misalignment(&self, seed: u64, arm: usize) -> f64 {
        let mut rng = NoiseRng::new(seed, JAW_STREAM + arm as u64);
        (self.misalignment_sigma * rng.standard_normal()).clamp(-self.free_play, self.free_play)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misalignments_over_seeds_have_the_given_spread_and_stay_in_the_free_play() {
        let jaw = JawClosing {
            misalignment_sigma: 2e-3,
            free_play: 1.0,
        };
        let n = 4000;
        let m: Vec<f64> = (0..n).map(|s| jaw.misalignment(s, 3)).collect();
        let mean = m.iter().sum::<f64>() / n as f64;
        let sd = (m.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        // standard error of the std: sigma / sqrt(2 n) = 2.2 % of sigma; 4 of them
        assert!((sd / 2e-3 - 1.0).abs() < 0.09, "std {sd}");
        assert!(mean.abs() < 4.0 * 2e-3 / (n as f64).sqrt(), "mean {mean}");
        let tight = JawClosing {
            misalignment_sigma: 2e-3,
            free_play: 1e-3,
        };
        let c: Vec<f64> = (0..n).map(|s| tight.misalignment(s, 0)).collect();
        assert!(c.iter().all(|x| x.abs() <= 1e-3));
        // P(|n| > 0.5) = 62 %: most draws sit at the stop
        let at_stop = c.iter().filter(|x| x.abs() == 1e-3).count() as f64 / n as f64;
        assert!((at_stop - 0.617).abs() < 0.04, "{at_stop}");
    }

    #[test]
    fn arms_close_independently() {
        let jaw = JawClosing {
            misalignment_sigma: 2e-3,
            free_play: 5e-3,
        };
        let a: Vec<f64> = (0..4).map(|i| jaw.misalignment(1, i)).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(a[i], a[j]);
            }
        }
    }

    #[test]
    fn bad_values_are_named() {
        let e = JawClosing {
            misalignment_sigma: -1.0,
            free_play: 5e-3,
        }
        .validate("arm4")
        .unwrap_err();
        assert!(e.to_string().contains("arm4.jaw.misalignment_sigma"), "{e}");
        let e = JawClosing {
            misalignment_sigma: 1e-3,
            free_play: f64::NAN,
        }
        .validate("arm1")
        .unwrap_err();
        assert!(e.to_string().contains("arm1.jaw.free_play"), "{e}");
    }
}

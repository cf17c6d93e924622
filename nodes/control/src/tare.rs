//! Taring the wrist force/torque sensor: what a user does to a JR3 on hardware before trusting it.
//!
//! A strain-gauge sensor reads the wrench plus an offset that drifts with temperature and time (the JR3's
//! warm-up, `coop_world::jr3` on the simulated side); its receiver offers no absolute zero. The
//! tare measures that offset as the mean, over `samples` steps, of the reading minus what an unbiased
//! sensor would read in the arm's present state: the gripper's weight at its centre of mass and, with the
//! object held at rest, the arm's share of the object's weight (the expectation
//! [`crate::arm_step::ArmOutput::expected_sensor_wrench`] gives, the same model the gravity compensation
//! uses). Taken with the gripper open and the tool mass known, it is the hardware procedure; taken while the
//! object is held, it also takes away any internal force present then (a jaw's initial tension, say), which
//! is the price of taring a closed grasp.
//!
//! The new offset replaces the old one over `blend_steps` steps, linearly, so the corrected wrench, and the
//! impedance (28) it drives, see a ramp instead of a step: the joint reference stays smooth. The first tare
//! of a sensor nobody used yet ([`SensorTare::request_initial`], a tare at start) is the exception: while it
//! averages the arm holds its impedance on the expected reading (as a controller started after its sensor
//! was tared), so the offset does not drive the arm into the object during the averaging, and the offset
//! found applies at once.
//!
//! ```
//! use coop_control::tare::SensorTare;
//! use nalgebra::Vector6;
//! let mut tare = SensorTare::new(4, 2);
//! let bias = Vector6::new(3.0, 0.0, -1.0, 0.0, 0.1, 0.0);
//! let expected = Vector6::new(0.0, 0.0, 7.8, 0.0, 0.0, 0.0);
//! assert!(tare.request());
//! for _ in 0..4 {
//!     // each step: subtract tare.offset() from the reading, then
//!     tare.observe(&(expected + bias), &expected);
//!     tare.advance();
//! }
//! // blended in over two steps, then held
//! assert_eq!(tare.offset(), bias * 0.5);
//! tare.advance();
//! assert_eq!(tare.offset(), bias);
//! tare.advance();
//! assert_eq!(tare.offset(), bias);
//! ```

use nalgebra::Vector6;

/// What the tare is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TarePhase {
    /// Applying its offset (zero until the first tare).
    Idle,
    /// Averaging: this many samples still to take.
    Averaging { remaining: usize },
    /// Moving from the previous offset to the new one: this many steps still to go.
    Blending { remaining: usize },
}

/// The sensor offset estimate and its application (see the module docs). Preallocated: no step allocates.
#[derive(Debug, Clone)]
pub struct SensorTare {
    samples: usize,
    blend_steps: usize,
    phase: TarePhase,
    /// The first tare of a sensor never used ([`SensorTare::request_initial`]): the arm holds while it
    /// averages and the offset is applied at once.
    initial: bool,
    sum: Vector6<f64>,
    /// The offset subtracted from the reading this step.
    offset: Vector6<f64>,
    /// The blend's start and end.
    from: Vector6<f64>,
    to: Vector6<f64>,
    /// Completed tares.
    count: u64,
}

impl SensorTare {
    /// A tare that averages `samples` steps (at least 1) and blends over `blend_steps` steps (0: at once).
    pub fn new(samples: usize, blend_steps: usize) -> Self {
        SensorTare {
            samples: samples.max(1),
            blend_steps,
            phase: TarePhase::Idle,
            initial: false,
            sum: Vector6::zeros(),
            offset: Vector6::zeros(),
            from: Vector6::zeros(),
            to: Vector6::zeros(),
            count: 0,
        }
    }

    /// Starts a tare; `false` (and nothing changes) while one is averaging already.
    pub fn request(&mut self) -> bool {
        if matches!(self.phase, TarePhase::Averaging { .. }) {
            return false;
        }
        self.sum = Vector6::zeros();
        self.phase = TarePhase::Averaging {
            remaining: self.samples,
        };
        true
    }

    /// Starts the first tare of a sensor the arm has not used yet (a tare at start): while it averages,
    /// [`SensorTare::holding`] says the arm must not act on the reading (it holds its impedance on the
    /// expected reading instead, as an arm tared before its controller starts); the offset found is applied
    /// at once, with nothing to blend from. `false` while a tare is averaging already.
    pub fn request_initial(&mut self) -> bool {
        let started = self.request();
        if started {
            self.initial = true;
        }
        started
    }

    /// True while the first tare ([`SensorTare::request_initial`]) averages: the reading is not to be used.
    pub fn holding(&self) -> bool {
        self.initial && matches!(self.phase, TarePhase::Averaging { .. })
    }

    /// The offset to subtract from this step's reading (sensor frame, (force; torque)).
    pub fn offset(&self) -> Vector6<f64> {
        self.offset
    }

    /// The phase.
    pub fn phase(&self) -> TarePhase {
        self.phase
    }

    /// Tares completed so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The offset of the last completed tare (where the blend goes).
    pub fn tare_target(&self) -> Vector6<f64> {
        self.to
    }

    /// Steps a tare averages.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Steps a new offset is blended in over.
    pub fn blend_steps(&self) -> usize {
        self.blend_steps
    }

    /// One step's raw reading and the reading an unbiased sensor would give now (both sensor frame): taken
    /// while averaging; the last sample starts the blend, which [`SensorTare::advance`] moves. Non-finite
    /// samples are skipped (the tare waits for finite ones).
    pub fn observe(&mut self, raw: &Vector6<f64>, expected: &Vector6<f64>) {
        if let TarePhase::Averaging { remaining } = self.phase {
            let d = raw - expected;
            if !d.iter().all(|x| x.is_finite()) {
                return;
            }
            self.sum += d;
            if remaining > 1 {
                self.phase = TarePhase::Averaging {
                    remaining: remaining - 1,
                };
            } else {
                self.from = self.offset;
                self.to = self.sum / self.samples as f64;
                self.count += 1;
                self.phase = TarePhase::Blending {
                    // nothing used the sensor before the first tare: no blend
                    remaining: if self.initial { 0 } else { self.blend_steps },
                };
                self.initial = false;
            }
        }
    }

    /// Moves the blend on by one step (call once per step after [`SensorTare::observe`]).
    pub fn advance(&mut self) {
        if let TarePhase::Blending { remaining } = self.phase {
            if remaining <= 1 {
                self.offset = self.to;
                self.phase = TarePhase::Idle;
            } else {
                let done = (self.blend_steps - remaining + 1) as f64 / self.blend_steps as f64;
                self.offset = self.from + (self.to - self.from) * done;
                self.phase = TarePhase::Blending {
                    remaining: remaining - 1,
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_of_reading_minus_expected_is_the_offset_noise_averages_out() {
        let bias = Vector6::new(2.0, -1.5, 0.5, 0.01, -0.02, 0.03);
        let mut t = SensorTare::new(1000, 0);
        assert!(t.request());
        assert!(!t.request(), "a second request while averaging is refused");
        let mut x: u64 = 7;
        for k in 0..1000 {
            // a deterministic +-0.5 N pattern and a moving expectation (the arm's pose changes)
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((x >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * Vector6::repeat(1.0);
            let expected = Vector6::new(0.0, 0.0, 7.8 + 0.001 * k as f64, 0.0, 0.0, 0.0);
            assert_eq!(
                t.offset(),
                Vector6::zeros(),
                "nothing applied while averaging"
            );
            t.observe(&(expected + bias + noise), &expected);
            t.advance();
        }
        assert_eq!(t.phase(), TarePhase::Idle);
        assert_eq!(t.count(), 1);
        // uniform noise of std 0.29: the mean of 1000 within 4 standard errors (0.037)
        assert!((t.offset() - bias).amax() < 0.04, "{:?}", t.offset());
    }

    #[test]
    fn a_new_offset_replaces_the_old_one_by_a_ramp_without_a_step() {
        let (a, b) = (Vector6::repeat(1.0), Vector6::repeat(5.0));
        let mut t = SensorTare::new(1, 4);
        t.request();
        t.observe(&a, &Vector6::zeros());
        for _ in 0..4 {
            t.advance();
        }
        assert_eq!(t.offset(), a);
        t.request();
        let mut seen = vec![t.offset()];
        t.observe(&b, &Vector6::zeros());
        for _ in 0..5 {
            t.advance();
            seen.push(t.offset());
        }
        assert_eq!(*seen.last().unwrap(), b);
        // 1 -> 2 -> 3 -> 4 -> 5: steps of a quarter of the change, none larger
        for w in seen.windows(2) {
            assert!((w[1] - w[0]).amax() <= 1.0 + 1e-12, "{seen:?}");
        }
        assert_eq!(seen[1], Vector6::repeat(2.0));
        assert_eq!(t.count(), 2);
    }

    #[test]
    fn the_initial_tare_holds_the_arm_and_applies_at_once() {
        let mut t = SensorTare::new(3, 500);
        assert!(!t.holding());
        assert!(t.request_initial());
        for _ in 0..3 {
            assert!(t.holding());
            t.observe(&Vector6::repeat(2.0), &Vector6::zeros());
            t.advance();
        }
        assert!(!t.holding());
        assert_eq!(
            t.offset(),
            Vector6::repeat(2.0),
            "no blend after the initial tare"
        );
        // a later tare blends and never holds
        t.request();
        assert!(!t.holding());
        for _ in 0..3 {
            t.observe(&Vector6::repeat(4.0), &Vector6::zeros());
            t.advance();
        }
        assert!(t.offset()[0] < 2.01, "{:?}", t.offset());
    }

    #[test]
    fn non_finite_samples_are_skipped() {
        let mut t = SensorTare::new(2, 0);
        t.request();
        t.observe(&Vector6::repeat(f64::NAN), &Vector6::zeros());
        assert_eq!(t.phase(), TarePhase::Averaging { remaining: 2 });
        t.observe(&Vector6::repeat(1.0), &Vector6::zeros());
        t.observe(&Vector6::repeat(3.0), &Vector6::zeros());
        t.advance();
        assert_eq!(t.offset(), Vector6::repeat(2.0));
        assert_eq!(t.phase(), TarePhase::Idle);
    }
}

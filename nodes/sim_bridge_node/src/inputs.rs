//! Lockstep input bookkeeping: per-source rings of future steps (protocol: inputs stamped in the past
//! are dropped, future ones buffered in a small fixed ring), preallocated, no allocation per message.

/// Step of a stamp: `k = round(ns / Ts_ns)`.
pub fn step_of(sec: i32, nanosec: u32, ts_ns: i64) -> i64 {
    let ns = sec as i64 * 1_000_000_000 + nanosec as i64;
    (ns + ts_ns / 2).div_euclid(ts_ns)
}

/// Stamp `(sec, nanosec)` of step `k`.
pub fn stamp_of(k: u64, ts_ns: i64) -> (i32, u32) {
    let ns = k as i64 * ts_ns;
    (
        ns.div_euclid(1_000_000_000) as i32,
        ns.rem_euclid(1_000_000_000) as u32,
    )
}

/// What happened to an offered input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offer {
    /// Stored for its step.
    Stored,
    /// Older than the step being waited for: dropped.
    Past,
    /// Too far ahead for the ring: dropped.
    TooFar,
    /// Same step offered twice: the newer one replaced it (an idempotent resend).
    Replaced,
}

/// Ring of `R` slots of `T` for the steps `k .. k + R` of one input source.
#[derive(Debug, Clone)]
pub struct StepRing<T> {
    slots: Vec<(Option<u64>, T)>,
}

impl<T: Clone> StepRing<T> {
    /// `depth` slots (at least 1), each initialised with `blank` (its buffers are reused).
    pub fn new(depth: usize, blank: T) -> Self {
        StepRing {
            slots: vec![(None, blank); depth.max(1)],
        }
    }

    /// Offers the input of step `step` while the consumer waits for step `current`; `fill` writes it
    /// into the slot's preallocated value.
    pub fn offer(&mut self, step: i64, current: u64, fill: impl FnOnce(&mut T)) -> Offer {
        if step < current as i64 {
            return Offer::Past;
        }
        let step = step as u64;
        let depth = self.slots.len() as u64;
        if step >= current + depth {
            return Offer::TooFar;
        }
        let slot = &mut self.slots[(step % depth) as usize];
        let replaced = slot.0 == Some(step);
        slot.0 = Some(step);
        fill(&mut slot.1);
        if replaced {
            Offer::Replaced
        } else {
            Offer::Stored
        }
    }

    /// The input of `step` if it arrived.
    pub fn get(&self, step: u64) -> Option<&T> {
        let slot = &self.slots[(step % self.slots.len() as u64) as usize];
        (slot.0 == Some(step)).then_some(&slot.1)
    }

    /// Has the input of `step` arrived?
    pub fn has(&self, step: u64) -> bool {
        self.get(step).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_trip_and_round_to_the_nearest_step() {
        let ts = 1_000_000;
        for k in [0u64, 1, 999, 1000, 123_456_789] {
            let (s, n) = stamp_of(k, ts);
            assert_eq!(step_of(s, n, ts), k as i64);
        }
        assert_eq!(step_of(0, 1_499_999, ts), 1);
        assert_eq!(step_of(0, 1_500_000, ts), 2);
        assert_eq!(step_of(2, 0, ts), 2000);
    }

    #[test]
    fn ring_keeps_future_drops_past_and_far() {
        let mut r = StepRing::new(4, 0.0f64);
        assert_eq!(r.offer(5, 5, |v| *v = 5.0), Offer::Stored);
        assert_eq!(r.offer(8, 5, |v| *v = 8.0), Offer::Stored);
        assert_eq!(r.offer(9, 5, |v| *v = 9.0), Offer::TooFar);
        assert_eq!(r.offer(4, 5, |v| *v = 4.0), Offer::Past);
        assert_eq!(r.offer(5, 5, |v| *v = 5.5), Offer::Replaced);
        assert_eq!(r.get(5), Some(&5.5));
        assert_eq!(r.get(8), Some(&8.0));
        assert!(!r.has(6) && !r.has(7) && !r.has(9));
        // Slot 1 (step 5) is reused by step 9 once the consumer moved on.
        assert_eq!(r.offer(9, 6, |v| *v = 9.0), Offer::Stored);
        assert!(!r.has(5));
        assert_eq!(r.get(9), Some(&9.0));
    }
}

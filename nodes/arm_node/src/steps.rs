//! Lockstep bookkeeping: step <-> stamp (`t_k = k Ts`, `k = round(ns / Ts_ns)`), and a small fixed ring
//! of per-step inputs (future steps are buffered, nothing allocates).

use coop_msgs::builtin_interfaces::Time;

/// Sample time in integer nanoseconds (`ts` rounded to 1 ns).
pub fn ts_nanos(ts: f64) -> i64 {
    (ts * 1e9).round().max(1.0) as i64
}

/// Step of a stamp: `round(ns / Ts_ns)`.
pub fn step_of(stamp: &Time, ts_ns: i64) -> i64 {
    let ns = stamp.to_nanos() as i128;
    let t = ts_ns as i128;
    (ns + t / 2).div_euclid(t) as i64
}

/// Stamp of step `k`: `t_k = k Ts`.
pub fn stamp_of(k: i64, ts_ns: i64) -> Time {
    Time::from_nanos(k.saturating_mul(ts_ns))
}

/// Fixed ring of `R` slots keyed by step (slot `k mod R`); a newer step evicts an older one.
#[derive(Debug, Clone)]
pub struct StepRing<T: Copy, const R: usize> {
    slots: [Option<(i64, T)>; R],
}

impl<T: Copy, const R: usize> Default for StepRing<T, R> {
    fn default() -> Self {
        StepRing { slots: [None; R] }
    }
}

impl<T: Copy, const R: usize> StepRing<T, R> {
    fn idx(k: i64) -> usize {
        k.rem_euclid(R as i64) as usize
    }
    /// Stores the value of step `k` (a resend of the same step replaces it).
    pub fn insert(&mut self, k: i64, v: T) {
        let i = Self::idx(k);
        match self.slots[i] {
            Some((old, _)) if old > k => {} // an older step never evicts a newer one
            _ => self.slots[i] = Some((k, v)),
        }
    }
    pub fn get(&self, k: i64) -> Option<T> {
        match self.slots[Self::idx(k)] {
            Some((s, v)) if s == k => Some(v),
            _ => None,
        }
    }
    pub fn contains(&self, k: i64) -> bool {
        self.get(k).is_some()
    }
    /// Smallest stored step greater than `after` (any if `None`).
    pub fn first_after(&self, after: Option<i64>) -> Option<i64> {
        self.slots
            .iter()
            .flatten()
            .map(|(k, _)| *k)
            .filter(|k| after.is_none_or(|a| *k > a))
            .min()
    }
    /// Newest stored step and its value.
    pub fn latest(&self) -> Option<(i64, T)> {
        self.slots.iter().flatten().copied().max_by_key(|(k, _)| *k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_trip_and_round() {
        let ts = ts_nanos(0.001);
        assert_eq!(ts, 1_000_000);
        for k in [0i64, 1, 999, 1000, 123_456_789] {
            assert_eq!(step_of(&stamp_of(k, ts), ts), k);
        }
        // a stamp off by 0.4 ms still maps to its step
        assert_eq!(step_of(&Time::from_nanos(5_000_000 + 400_000), ts), 5);
        assert_eq!(step_of(&Time::from_nanos(5_000_000 - 400_000), ts), 5);
        assert_eq!(
            stamp_of(1500, ts),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
    }

    #[test]
    fn ring_keeps_recent_steps() {
        let mut r: StepRing<f64, 4> = StepRing::default();
        r.insert(3, 3.0);
        r.insert(4, 4.0);
        r.insert(7, 7.0); // evicts 3
        assert_eq!(r.get(3), None);
        assert_eq!(r.get(4), Some(4.0));
        r.insert(3, 33.0); // older than 7 in the same slot: ignored
        assert_eq!(r.get(7), Some(7.0));
        assert_eq!(r.first_after(Some(4)), Some(7));
        assert_eq!(r.first_after(None), Some(4));
        assert_eq!(r.latest(), Some((7, 7.0)));
        r.insert(4, 44.0);
        assert_eq!(r.get(4), Some(44.0));
    }
}

//! The per-step input ring of every stepped node (protocol: "Past, duplicate and future messages"): `R`
//! slots keyed by step (slot `k mod R`), allocated once with the ring, so nothing allocates per message.

use crate::{Offer, StepClass};

/// A fixed ring of `R` slots of `T`, slot `k mod R` holding the value of step `k`.
///
/// Two ways in, one per eviction rule of the protocol:
/// - [`StepRing::insert`] / [`StepRing::insert_with`]: a newer step evicts an older one in its slot, an
///   older one never evicts a newer one, a repeated step replaces its value (arm, coordinator,
///   internal wrench);
/// - [`StepRing::offer`]: against the step its consumer waits for, past steps and steps beyond the ring
///   are refused ([`Offer`]; the sim bridge).
///
/// Every slot's value is preallocated (by [`StepRing::new`] from a blank, or `T::default()`); a value
/// filled in place ([`StepRing::insert_with`], [`StepRing::offer`]) keeps its buffers.
#[derive(Debug, Clone)]
pub struct StepRing<T, const R: usize> {
    steps: [Option<i64>; R],
    values: [T; R],
}

impl<T: Default, const R: usize> Default for StepRing<T, R> {
    fn default() -> Self {
        StepRing {
            steps: [None; R],
            values: std::array::from_fn(|_| T::default()),
        }
    }
}

impl<T, const R: usize> StepRing<T, R> {
    /// Slots of the ring: the steps it holds at once.
    pub const DEPTH: usize = R;

    /// A ring whose every slot starts as a copy of `blank` (its buffers are then reused).
    pub fn new(blank: T) -> Self
    where
        T: Clone,
    {
        StepRing {
            steps: [None; R],
            values: std::array::from_fn(|_| blank.clone()),
        }
    }

    fn idx(k: i64) -> usize {
        k.rem_euclid(R as i64) as usize
    }

    /// The step held in the slot of step `k` (`k` itself, an older or a newer one), None if empty.
    pub fn occupant(&self, k: i64) -> Option<i64> {
        self.steps[Self::idx(k)]
    }

    /// Writes the value of step `k` in place with `fill`, unless its slot holds a newer step (an older
    /// step never evicts a newer one). Returns true if written.
    pub fn insert_with(&mut self, k: i64, fill: impl FnOnce(&mut T)) -> bool {
        let i = Self::idx(k);
        if self.steps[i].is_some_and(|old| old > k) {
            return false;
        }
        self.steps[i] = Some(k);
        fill(&mut self.values[i]);
        true
    }

    /// Stores `v` as the value of step `k`, as [`StepRing::insert_with`].
    pub fn insert(&mut self, k: i64, v: T) -> bool {
        self.insert_with(k, |slot| *slot = v)
    }

    /// Offers the input of `step` while its consumer waits for step `waiting_for`: stored (filled in
    /// place by `fill`) if `waiting_for <= step < waiting_for + R`, else refused as [`Offer::Past`] or
    /// [`Offer::TooFar`]. A repeated step is [`Offer::Replaced`].
    pub fn offer(&mut self, step: i64, waiting_for: i64, fill: impl FnOnce(&mut T)) -> Offer {
        match StepClass::within(step, Some(waiting_for - 1), R) {
            StepClass::Past | StepClass::Duplicate => return Offer::Past,
            StepClass::TooFar => return Offer::TooFar,
            StepClass::Future => {}
        }
        let i = Self::idx(step);
        let replaced = self.steps[i] == Some(step);
        self.steps[i] = Some(step);
        fill(&mut self.values[i]);
        if replaced {
            Offer::Replaced
        } else {
            Offer::Stored
        }
    }

    /// The value of step `k`, if the ring holds it.
    pub fn get_ref(&self, k: i64) -> Option<&T> {
        let i = Self::idx(k);
        (self.steps[i] == Some(k)).then(|| &self.values[i])
    }

    /// The value of step `k` to change in place, if the ring holds it.
    pub fn get_mut(&mut self, k: i64) -> Option<&mut T> {
        let i = Self::idx(k);
        (self.steps[i] == Some(k)).then(|| &mut self.values[i])
    }

    /// Does the ring hold step `k`?
    pub fn contains(&self, k: i64) -> bool {
        self.steps[Self::idx(k)] == Some(k)
    }

    /// Empties the slot of step `k` (if it holds `k`).
    pub fn remove(&mut self, k: i64) {
        let i = Self::idx(k);
        if self.steps[i] == Some(k) {
            self.steps[i] = None;
        }
    }

    /// Empties every slot whose step and value fail `keep`; returns how many were emptied.
    pub fn retain(&mut self, mut keep: impl FnMut(i64, &T) -> bool) -> usize {
        let mut n = 0;
        for (s, v) in self.steps.iter_mut().zip(&self.values) {
            if let Some(k) = *s {
                if !keep(k, v) {
                    *s = None;
                    n += 1;
                }
            }
        }
        n
    }

    /// The steps held, in slot order.
    pub fn steps(&self) -> impl Iterator<Item = i64> + '_ {
        self.steps.iter().flatten().copied()
    }

    /// Smallest held step greater than `after` (any if `None`): the oldest step not yet computed.
    pub fn first_after(&self, after: Option<i64>) -> Option<i64> {
        self.steps().filter(|k| after.is_none_or(|a| *k > a)).min()
    }

    /// Newest held step.
    pub fn latest_step(&self) -> Option<i64> {
        self.steps().max()
    }
}

impl<T: Copy, const R: usize> StepRing<T, R> {
    /// A copy of the value of step `k`, if the ring holds it.
    pub fn get(&self, k: i64) -> Option<T> {
        self.get_ref(k).copied()
    }

    /// Newest held step and (a copy of) its value.
    pub fn latest(&self) -> Option<(i64, T)> {
        self.latest_step().map(|k| (k, self.values[Self::idx(k)]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_newer_step_evicts_an_older_one_never_the_reverse() {
        let mut r: StepRing<f64, 4> = StepRing::default();
        assert!(r.insert(3, 3.0));
        r.insert(4, 4.0);
        assert!(r.insert(7, 7.0)); // slot 3: evicts step 3
        assert_eq!(r.get(3), None);
        assert_eq!(r.occupant(3), Some(7));
        assert_eq!(r.get(4), Some(4.0));
        assert!(!r.insert(3, 33.0)); // older than 7 in the same slot: ignored
        assert_eq!(r.get(7), Some(7.0));
        assert_eq!(r.first_after(Some(4)), Some(7));
        assert_eq!(r.first_after(None), Some(4));
        assert_eq!(r.first_after(Some(7)), None);
        assert_eq!(r.latest(), Some((7, 7.0)));
        r.insert(4, 44.0); // a repeated step replaces its value
        assert_eq!(r.get(4), Some(44.0));
        let mut steps: Vec<i64> = r.steps().collect();
        steps.sort();
        assert_eq!(steps, [4, 7]);
        assert_eq!(StepRing::<f64, 4>::DEPTH, 4);
    }

    #[test]
    fn negative_steps_have_their_own_slots() {
        let mut r: StepRing<i64, 4> = StepRing::default();
        r.insert(-1, -1);
        r.insert(3, 3); // -1 mod 4 = 3: evicts -1
        assert_eq!(r.get(-1), None);
        assert_eq!(r.get(3), Some(3));
    }

    #[test]
    fn offer_keeps_the_window_of_the_awaited_step() {
        let mut r: StepRing<f64, 4> = StepRing::new(0.0);
        assert_eq!(r.offer(5, 5, |v| *v = 5.0), Offer::Stored);
        assert_eq!(r.offer(8, 5, |v| *v = 8.0), Offer::Stored);
        assert_eq!(r.offer(9, 5, |v| *v = 9.0), Offer::TooFar);
        assert_eq!(r.offer(4, 5, |v| *v = 4.0), Offer::Past);
        assert_eq!(r.offer(5, 5, |v| *v = 5.5), Offer::Replaced);
        assert_eq!(r.get_ref(5), Some(&5.5));
        assert_eq!(r.get_ref(8), Some(&8.0));
        assert!(!r.contains(6) && !r.contains(7) && !r.contains(9));
        // slot 1 (step 5) is reused by step 9 once the consumer moved on
        assert_eq!(r.offer(9, 6, |v| *v = 9.0), Offer::Stored);
        assert!(!r.contains(5));
        assert_eq!(r.get_ref(9), Some(&9.0));
        // waiting for step 0: nothing before it
        let mut r: StepRing<u8, 2> = StepRing::new(0);
        assert_eq!(r.offer(-1, 0, |_| {}), Offer::Past);
        assert_eq!(r.offer(0, 0, |_| {}), Offer::Stored);
        assert_eq!(r.offer(2, 0, |_| {}), Offer::TooFar);
    }

    #[test]
    fn values_are_filled_in_place_and_keep_their_buffers() {
        let mut r: StepRing<Vec<f64>, 2> = StepRing::new(Vec::with_capacity(8));
        r.insert_with(0, |v| {
            v.clear();
            v.extend_from_slice(&[1.0, 2.0]);
        });
        let p = r.get_ref(0).unwrap().as_ptr();
        r.insert_with(2, |v| {
            v.clear();
            v.push(3.0);
        });
        assert_eq!(r.get_ref(2).unwrap().as_ptr(), p, "same buffer");
        assert_eq!(r.get_ref(2), Some(&vec![3.0]));
        r.get_mut(2).unwrap().push(4.0);
        assert_eq!(r.get_ref(2), Some(&vec![3.0, 4.0]));
    }

    #[test]
    fn remove_and_retain_empty_slots() {
        let mut r: StepRing<i64, 8> = StepRing::default();
        for k in 0..6 {
            r.insert(k, 10 * k);
        }
        r.remove(9); // not held: nothing happens
        r.remove(1);
        assert!(!r.contains(1));
        assert_eq!(r.retain(|k, v| k >= 3 || *v == 0), 1); // step 2
        let mut steps: Vec<i64> = r.steps().collect();
        steps.sort();
        assert_eq!(steps, [0, 3, 4, 5]);
        assert_eq!(r.latest_step(), Some(5));
    }
}

//! Which step to compute, and when: the wrist wrenches of every arm gathered per STEP (not per arm), without
//! ROS, so the node's bookkeeping is tested on its own.
//!
//! # Why per step
//! The arms with the issue-9 options wait in lockstep for `/object/internal_wrench(k-1)` before computing
//! step `k`, but the sim bridge publishes step `k` as soon as every arm's reference of `k-1` is in, so the
//! node routinely has two steps of one arm queued before the other arms' older step has been read. Session
//! 2 kept ONE latest wrench per arm: reading arm 1's `k` before arm 2's `k-1` overwrote arm 1's `k-1`, step
//! `k-1` never completed and was silently skipped (~0.7 % of steps, each costing the arms their 50 ms
//! patience). Here each step has its own slot in a ring of [`RING`] steps (a [`coop_lockstep::StepRing`]: a
//! newer step evicts an older one, never the reverse), so with per-arm FIFO delivery
//! (in memory or one reliable DDS writer per arm) steps complete in order and none is skipped, whatever the
//! order in which the arms' queues are read.
//!
//! # Resends
//! A lockstep sim bridge that waits too long resends every output of its current step `k`. Once every arm's
//! wrench of an already published step has come again, [`Collector::offer`] answers [`Offer::Resent`]: the
//! node republishes its results of `k-1` and `k` (what a waiting arm needs), computed once, unchanged. A
//! resent wrench of a step still incomplete just replaces the stored one (idempotent).
//!
//! # Realtime
//! A newer complete step supersedes older incomplete ones (a lost sample must not hold the node back); they
//! are counted ([`Collector::superseded`]) and their late wrenches dropped ([`Offer::Late`]).

use coop_lockstep::{StepClass, StepRing};
use nalgebra::Vector6;

use crate::analysis::ArmWrenches;

/// Largest team the node handles: the size of the fixed per-step slots of the ring (bookkeeping only;
/// the maths, [`crate::analysis::split`] and `coop_control::team`, takes any number of arms).
pub const MAX_ARMS: usize = 8;

/// Steps kept (one slot each, indexed by `k mod RING`; also the node's wrench queue depth).
pub const RING: usize = 64;

/// What an offered wrench led to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offer {
    /// Stored; the step still misses another arm's wrench (or it was a partial resend).
    Pending,
    /// The step is complete for the first time: compute it ([`Collector::wrenches`]), store the result
    /// ([`Collector::set_result`]) and publish it.
    Complete(i64),
    /// Every arm has resent this already published step: republish the results of `k-1` and `k`.
    Resent(i64),
    /// Older than a published step (superseded, or out of the ring): dropped.
    Late,
    /// Not an arm of the team: dropped.
    UnknownArm,
}

/// One step's wrenches (the step is the ring's key).
#[derive(Debug, Clone, Copy)]
struct Slot {
    stamp: (i32, u32),
    have: u32,
    resent: u32,
    published: bool,
    raw: [Vector6<f64>; MAX_ARMS],
    result: [ArmWrenches; MAX_ARMS],
}

impl Slot {
    fn empty() -> Slot {
        Slot {
            stamp: (0, 0),
            have: 0,
            resent: 0,
            published: false,
            raw: [Vector6::zeros(); MAX_ARMS],
            result: [ArmWrenches::default(); MAX_ARMS],
        }
    }
}

/// The wrenches of the last [`RING`] steps, per arm. Preallocated; nothing allocates per offer.
#[derive(Debug, Clone)]
pub struct Collector {
    n: usize,
    all: u32,
    slots: Box<StepRing<Slot, RING>>,
    newest_published: i64,
    superseded: u64,
    late: u64,
}

impl Collector {
    /// A collector for `n` arms (1..=MAX_ARMS; more are clamped: the node refuses them earlier).
    pub fn new(n: usize) -> Collector {
        let n = n.clamp(1, MAX_ARMS);
        Collector {
            n,
            all: (1u32 << n) - 1,
            slots: Box::new(StepRing::new(Slot::empty())),
            newest_published: i64::MIN,
            superseded: 0,
            late: 0,
        }
    }

    /// Number of arms.
    pub fn arms(&self) -> usize {
        self.n
    }

    /// Incomplete steps dropped because a newer one completed first (0 in lockstep without loss).
    pub fn superseded(&self) -> u64 {
        self.superseded
    }

    /// Wrenches dropped as [`Offer::Late`].
    pub fn late(&self) -> u64 {
        self.late
    }

    /// The newest published step (None before the first).
    pub fn newest_published(&self) -> Option<i64> {
        (self.newest_published != i64::MIN).then_some(self.newest_published)
    }

    /// Arm `arm`'s wrist wrench of step `k` (`stamp`: its header stamp, kept for the output).
    pub fn offer(&mut self, arm: usize, k: i64, stamp: (i32, u32), wrench: Vector6<f64>) -> Offer {
        if arm >= self.n {
            return Offer::UnknownArm;
        }
        let bit = 1u32 << arm;
        if let Some(slot) = self.slots.get_mut(k).filter(|s| s.published) {
            // a resend of a published step
            slot.resent |= bit;
            if slot.resent == self.all {
                slot.resent = 0;
                return Offer::Resent(k);
            }
            return Offer::Pending;
        }
        let occupant = self.slots.occupant(k);
        if StepClass::of(k, self.newest_published()) == StepClass::Past
            || occupant.is_some_and(|o| o > k)
        {
            // superseded by a newer published step, or older than what the ring holds
            self.late += 1;
            return Offer::Late;
        }
        if occupant != Some(k) {
            let evicted = occupant.and_then(|o| self.slots.get_ref(o));
            if evicted.is_some_and(|s| !s.published && s.have != 0) {
                self.superseded += 1; // an incomplete step RING steps behind: it will never complete
            }
            self.slots.insert(
                k,
                Slot {
                    stamp,
                    ..Slot::empty()
                },
            );
        }
        let all = self.all;
        let slot = self.slots.get_mut(k).expect("stored above");
        slot.raw[arm] = wrench;
        slot.have |= bit;
        if slot.have != all {
            return Offer::Pending;
        }
        slot.stamp = stamp;
        slot.published = true;
        self.newest_published = k;
        // older incomplete steps can no longer be published in order: drop them (their late wrenches
        // are then older than the newest published step: Late)
        self.superseded +=
            self.slots
                .retain(|s, v| !(s < k && !v.published && v.have != 0)) as u64;
        Offer::Complete(k)
    }

    /// The wrenches of a complete step `k` (arm order), None if it is not in the ring.
    pub fn wrenches(&self, k: i64) -> Option<&[Vector6<f64>]> {
        let n = self.n;
        self.slots
            .get_ref(k)
            .filter(|s| s.published)
            .map(|s| &s.raw[..n])
    }

    /// Stores the computed result of step `k` (for republishing it on a resend).
    pub fn set_result(&mut self, k: i64, result: &[ArmWrenches]) {
        let n = self.n;
        if let Some(s) = self.slots.get_mut(k).filter(|s| s.published) {
            let m = result.len().min(n);
            s.result[..m].copy_from_slice(&result[..m]);
        }
    }

    /// The stored result of a published step `k` and its stamp, None if it is not in the ring.
    pub fn result(&self, k: i64) -> Option<(&[ArmWrenches], (i32, u32))> {
        let n = self.n;
        self.slots
            .get_ref(k)
            .filter(|s| s.published)
            .map(|s| (&s.result[..n], s.stamp))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(arm: usize, k: i64) -> Vector6<f64> {
        Vector6::new(arm as f64, k as f64, 0.0, 0.0, 0.0, 1.0)
    }

    fn offer(c: &mut Collector, arm: usize, k: i64) -> Offer {
        c.offer(arm, k, (0, k as u32), w(arm, k))
    }

    #[test]
    fn a_step_completes_once_every_arm_is_in_and_keeps_each_arms_wrench() {
        let mut c = Collector::new(3);
        assert_eq!(offer(&mut c, 0, 0), Offer::Pending);
        assert_eq!(offer(&mut c, 2, 0), Offer::Pending);
        assert_eq!(offer(&mut c, 1, 0), Offer::Complete(0));
        let ws = c.wrenches(0).unwrap();
        assert_eq!(ws.len(), 3);
        for (i, x) in ws.iter().enumerate() {
            assert_eq!(*x, w(i, 0));
        }
        assert_eq!(c.newest_published(), Some(0));
        assert_eq!(offer(&mut c, 3, 1), Offer::UnknownArm);
    }

    /// The session-2 failure: arm 0's queue holds k and k+1 before the others' k is read.
    #[test]
    fn an_arm_a_step_ahead_skips_nothing() {
        let mut c = Collector::new(4);
        let mut completed = vec![];
        for k in 0..100 {
            // arm 0 is always one step ahead of the others
            if k == 0 {
                assert_eq!(offer(&mut c, 0, 0), Offer::Pending);
            }
            let _ = offer(&mut c, 0, k + 1);
            for arm in 1..4 {
                if let Offer::Complete(s) = offer(&mut c, arm, k) {
                    assert_eq!(
                        c.wrenches(s).unwrap()[0],
                        w(0, s),
                        "arm 0's own step-{s} wrench"
                    );
                    completed.push(s);
                }
            }
        }
        assert_eq!(completed, (0..100).collect::<Vec<_>>());
        assert_eq!(c.superseded(), 0);
        assert_eq!(c.late(), 0);
    }

    #[test]
    fn a_full_resend_of_a_published_step_asks_for_a_republish_and_a_partial_one_does_not() {
        let mut c = Collector::new(2);
        offer(&mut c, 0, 5);
        assert_eq!(offer(&mut c, 1, 5), Offer::Complete(5));
        let r = [ArmWrenches::default(); 2];
        c.set_result(5, &r);
        assert_eq!(offer(&mut c, 1, 5), Offer::Pending);
        assert_eq!(offer(&mut c, 0, 5), Offer::Resent(5));
        // a second full resend is a second republish, never a second computation
        assert_eq!(offer(&mut c, 0, 5), Offer::Pending);
        assert_eq!(offer(&mut c, 1, 5), Offer::Resent(5));
        assert!(c.result(5).is_some());
        assert!(c.result(4).is_none());
        // a resent wrench of an incomplete step replaces the stored one
        offer(&mut c, 0, 6);
        c.offer(0, 6, (0, 6), w(9, 9));
        assert_eq!(offer(&mut c, 1, 6), Offer::Complete(6));
        assert_eq!(c.wrenches(6).unwrap()[0], w(9, 9));
    }

    #[test]
    fn a_newer_complete_step_supersedes_an_incomplete_one() {
        let mut c = Collector::new(2);
        offer(&mut c, 0, 1); // arm 1's step 1 is lost
        offer(&mut c, 0, 2);
        assert_eq!(offer(&mut c, 1, 2), Offer::Complete(2));
        assert_eq!(c.superseded(), 1);
        assert_eq!(offer(&mut c, 1, 1), Offer::Late);
        assert!(c.wrenches(1).is_none());
        assert_eq!(c.late(), 1);
    }

    #[test]
    fn the_ring_wraps_without_mixing_steps() {
        let mut c = Collector::new(2);
        for k in 0..(5 * RING as i64) {
            offer(&mut c, 1, k);
            assert_eq!(offer(&mut c, 0, k), Offer::Complete(k));
            assert_eq!(c.wrenches(k).unwrap()[1], w(1, k));
        }
        // a step older than the ring holds is late, not mistaken for the one in its slot
        let k = 5 * RING as i64 - 1;
        assert_eq!(offer(&mut c, 0, k - RING as i64), Offer::Late);
        assert_eq!(c.superseded(), 0);
    }
}

//! [`DelayLine`]: the schedule of one subscription, which holds each message until its due
//! time (delay, jitter, a resend) and swaps neighbours (reorder), counting what it does.

use std::cmp::Ordering as CmpOrdering;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

use super::decider::Verdict;

const LINE_CAPACITY: usize = 64;

/// What happened on one subscription.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkCounts {
    /// Messages taken from DDS.
    pub received: u64,
    pub dropped: u64,
    /// Lost and resent (`retransmit`), hence late.
    pub retransmitted: u64,
    /// Messages released later than received (delay or jitter > 0).
    pub delayed: u64,
    /// Messages held back to be released after their successor.
    pub reordered: u64,
    /// Of those, released by the `hold` bound because no successor came in time.
    pub reorder_timeouts: u64,
    /// Messages handed to the subscription's queue.
    pub delivered: u64,
}

struct Pending<T> {
    due: Instant,
    seq: u64,
    msg: T,
}

impl<T> PartialEq for Pending<T> {
    fn eq(&self, o: &Self) -> bool {
        self.due == o.due && self.seq == o.seq
    }
}
impl<T> Eq for Pending<T> {}
impl<T> PartialOrd for Pending<T> {
    fn partial_cmp(&self, o: &Self) -> Option<CmpOrdering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for Pending<T> {
    /// Reversed: the max-heap's top is the earliest (due, seq).
    fn cmp(&self, o: &Self) -> CmpOrdering {
        (o.due, o.seq).cmp(&(self.due, self.seq))
    }
}

/// The schedule of one subscription (no DDS, no thread: unit-testable): admits messages with their
/// verdicts, releases them through `out` in order of (due time, arrival).
pub struct DelayLine<T> {
    heap: BinaryHeap<Pending<T>>,
    held: Option<Pending<T>>,
    seq: u64,
    /// Due time of the last scheduled message (jitter never releases before it).
    last_due: Option<Instant>,
    hold: Duration,
    counts: LinkCounts,
}

impl<T> DelayLine<T> {
    pub fn new(hold: Duration) -> Self {
        DelayLine {
            heap: BinaryHeap::with_capacity(LINE_CAPACITY),
            held: None,
            seq: 0,
            last_due: None,
            hold,
            counts: LinkCounts::default(),
        }
    }

    pub fn counts(&self) -> LinkCounts {
        self.counts
    }

    /// Messages waiting (delayed or held).
    pub fn pending(&self) -> usize {
        self.heap.len() + usize::from(self.held.is_some())
    }

    fn next_seq(&mut self) -> u64 {
        self.seq += 1;
        self.seq
    }

    /// Takes one message received at `now`. Messages due now go to `out` at once; returns the due
    /// time the timer must wake up for, if something was queued.
    pub fn admit(
        &mut self,
        msg: T,
        v: Verdict,
        now: Instant,
        out: &mut impl FnMut(T),
    ) -> Option<Instant> {
        self.counts.received += 1;
        if v.lost {
            self.counts.dropped += 1;
            return None;
        }
        let mut due = now + v.delay;
        if let Some(last) = self.last_due {
            due = due.max(last);
        }
        if v.delay > Duration::ZERO {
            self.counts.delayed += 1;
        }
        if v.retransmitted {
            self.counts.retransmitted += 1;
        }
        if v.reorder && self.held.is_none() {
            self.counts.reordered += 1;
            let seq = self.next_seq();
            let until = due.max(now + self.hold);
            self.held = Some(Pending {
                due: until,
                seq,
                msg,
            });
            return Some(until);
        }
        self.last_due = Some(due);
        let mut wake = None;
        if due <= now && self.heap.is_empty() {
            self.counts.delivered += 1;
            out(msg);
        } else {
            let seq = self.next_seq();
            self.heap.push(Pending { due, seq, msg });
            wake = Some(due);
        }
        if let Some(h) = self.held.take() {
            // the held one goes right after this one
            if wake.is_none() {
                self.counts.delivered += 1;
                out(h.msg);
            } else {
                let seq = self.next_seq();
                self.heap.push(Pending {
                    due,
                    seq,
                    msg: h.msg,
                });
            }
        }
        wake
    }

    /// Releases everything due at `now` in order; returns the next due time.
    pub fn release_due(&mut self, now: Instant, out: &mut impl FnMut(T)) -> Option<Instant> {
        while self.heap.peek().is_some_and(|p| p.due <= now) {
            let p = self.heap.pop().expect("peeked");
            self.counts.delivered += 1;
            out(p.msg);
        }
        if self.held.as_ref().is_some_and(|h| h.due <= now) {
            let h = self.held.take().expect("checked");
            self.counts.reorder_timeouts += 1;
            self.counts.delivered += 1;
            self.last_due = Some(self.last_due.map_or(h.due, |l| l.max(h.due)));
            out(h.msg);
        }
        self.next_due()
    }

    pub fn next_due(&self) -> Option<Instant> {
        match (
            self.heap.peek().map(|p| p.due),
            self.held.as_ref().map(|h| h.due),
        ) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link_faults::{Decider, LinkFaultConfig, LinkFaultSpec};

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    fn verdict(lost: bool, delay_ms: u64, reorder: bool) -> Verdict {
        Verdict {
            lost,
            retransmitted: false,
            delay: ms(delay_ms),
            reorder,
        }
    }

    #[test]
    fn no_faults_passes_through_at_once() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        for i in 0..5 {
            assert_eq!(
                l.admit(i, verdict(false, 0, false), t0, &mut |m| got.push(m)),
                None
            );
        }
        assert_eq!(got, vec![0, 1, 2, 3, 4]);
        assert_eq!(l.counts().delivered, 5);
        assert_eq!(l.counts().delayed, 0);
    }

    #[test]
    fn loss_drops_and_counts() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        for i in 0..6 {
            l.admit(i, verdict(i % 3 == 1, 0, false), t0, &mut |m| got.push(m));
        }
        assert_eq!(got, vec![0, 2, 3, 5]);
        let c = l.counts();
        assert_eq!((c.received, c.dropped, c.delivered), (6, 2, 4));
    }

    #[test]
    fn delay_releases_at_the_due_time_in_order() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        // received 1 ms apart, 5 ms delay
        for i in 0..4u64 {
            let due = l.admit(i, verdict(false, 5, false), t0 + ms(i), &mut |m| {
                got.push(m)
            });
            assert_eq!(due, Some(t0 + ms(i + 5)));
        }
        assert!(got.is_empty());
        assert_eq!(
            l.release_due(t0 + ms(4), &mut |m| got.push(m)),
            Some(t0 + ms(5))
        );
        assert!(got.is_empty(), "nothing before its due time");
        assert_eq!(
            l.release_due(t0 + ms(6), &mut |m| got.push(m)),
            Some(t0 + ms(7))
        );
        assert_eq!(got, vec![0, 1]);
        assert_eq!(l.release_due(t0 + ms(100), &mut |m| got.push(m)), None);
        assert_eq!(got, vec![0, 1, 2, 3]);
        assert_eq!(l.counts().delayed, 4);
        assert_eq!(l.pending(), 0);
    }

    #[test]
    fn jitter_never_reorders() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        // message 0 gets 8 ms, message 1 (1 ms later) only 2 ms: it must wait for 0
        l.admit(0, verdict(false, 8, false), t0, &mut |m| got.push(m));
        let due1 = l.admit(1, verdict(false, 2, false), t0 + ms(1), &mut |m| {
            got.push(m)
        });
        assert_eq!(due1, Some(t0 + ms(8)));
        l.release_due(t0 + ms(5), &mut |m| got.push(m));
        assert!(got.is_empty());
        l.release_due(t0 + ms(8), &mut |m| got.push(m));
        assert_eq!(got, vec![0, 1]);
    }

    #[test]
    fn reorder_swaps_neighbours() {
        let mut l = DelayLine::new(ms(50));
        let t0 = Instant::now();
        let mut got = vec![];
        let mut out = |m| got.push(m);
        l.admit(0, verdict(false, 0, false), t0, &mut out);
        assert!(l.admit(1, verdict(false, 0, true), t0, &mut out).is_some());
        l.admit(2, verdict(false, 0, false), t0 + ms(1), &mut out);
        l.admit(3, verdict(false, 0, true), t0 + ms(2), &mut out);
        // a lost message does not release the held one
        l.admit(4, verdict(true, 0, false), t0 + ms(3), &mut out);
        l.admit(5, verdict(false, 0, false), t0 + ms(4), &mut out);
        assert_eq!(got, vec![0, 2, 1, 5, 3]);
        let c = l.counts();
        assert_eq!(
            (c.reordered, c.reorder_timeouts, c.dropped, c.delivered),
            (2, 0, 1, 5)
        );
    }

    #[test]
    fn reorder_with_delay_goes_after_the_successor() {
        let mut l = DelayLine::new(ms(15));
        let t0 = Instant::now();
        let mut got = vec![];
        l.admit(0, verdict(false, 5, true), t0, &mut |m| got.push(m));
        l.admit(1, verdict(false, 5, false), t0 + ms(1), &mut |m| {
            got.push(m)
        });
        l.release_due(t0 + ms(5), &mut |m| got.push(m));
        assert!(got.is_empty(), "0 is held until 1 is due at 6 ms");
        l.release_due(t0 + ms(6), &mut |m| got.push(m));
        assert_eq!(got, vec![1, 0]);
    }

    #[test]
    fn a_held_message_is_released_by_the_hold_bound() {
        let mut l = DelayLine::new(ms(20));
        let t0 = Instant::now();
        let mut got = vec![];
        let due = l.admit(7, verdict(false, 5, true), t0, &mut |m| got.push(m));
        assert_eq!(due, Some(t0 + ms(20)));
        assert_eq!(
            l.release_due(t0 + ms(19), &mut |m| got.push(m)),
            Some(t0 + ms(20))
        );
        assert!(got.is_empty());
        assert_eq!(l.release_due(t0 + ms(20), &mut |m| got.push(m)), None);
        assert_eq!(got, vec![7]);
        assert_eq!(l.counts().reorder_timeouts, 1);
        // a later message is not released before the held one was
        let d = l.admit(8, verdict(false, 1, false), t0 + ms(10), &mut |m| {
            got.push(m)
        });
        assert_eq!(d, Some(t0 + ms(20)));
    }

    #[test]
    fn counts_match_a_long_random_schedule() {
        // every admitted message is delivered exactly once, in an order that differs from arrival only
        // by the swaps counted
        let spec = LinkFaultSpec {
            loss: 0.05,
            delay: ms(5),
            jitter: ms(1),
            reorder: 0.05,
            hold: ms(16),
            retransmit: None,
        };
        let mut d = Decider::new(spec, 42);
        let mut l = DelayLine::new(spec.hold);
        let t0 = Instant::now();
        let mut got: Vec<u32> = vec![];
        for i in 0..20_000u32 {
            let now = t0 + Duration::from_micros(1000 * i as u64);
            l.release_due(now, &mut |m| got.push(m));
            l.admit(i, d.decide(), now, &mut |m| got.push(m));
        }
        l.release_due(t0 + Duration::from_secs(3600), &mut |m| got.push(m));
        let c = l.counts();
        assert_eq!(c.received, 20_000);
        assert_eq!(c.delivered + c.dropped, c.received);
        assert_eq!(got.len() as u64, c.delivered);
        let mut sorted = got.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), got.len(), "no duplicates");
        let inversions = got.windows(2).filter(|w| w[0] > w[1]).count() as u64;
        assert!(inversions <= c.reordered, "{inversions} > {}", c.reordered);
        assert!(inversions >= c.reordered - c.reorder_timeouts - 1);
        assert!((c.dropped as f64 / 20_000.0 - 0.05).abs() < 0.01);
        assert!((c.reordered as f64 / c.received as f64 - 0.05 * 0.95).abs() < 0.012);
    }

    #[test]
    fn retransmit_turns_loss_into_a_late_in_order_delivery() {
        let spec = LinkFaultSpec {
            loss: 0.3,
            delay: ms(5),
            retransmit: Some(ms(100)),
            reorder: 0.5,
            ..Default::default()
        };
        let mut d = Decider::new(spec, 9);
        let mut l = DelayLine::new(spec.hold);
        let t0 = Instant::now();
        let mut got: Vec<(u32, Instant)> = vec![];
        let n = 2000u32;
        for i in 0..n {
            let now = t0 + ms(i as u64);
            l.release_due(now, &mut |m| got.push((m, now)));
            let v = d.decide();
            assert!(!v.lost);
            if v.retransmitted {
                assert_eq!(v.delay, ms(105));
                assert!(!v.reorder, "a resent message is not also swapped");
            }
            l.admit(i, v, now, &mut |m| got.push((m, now)));
        }
        let end = t0 + Duration::from_secs(10);
        l.release_due(end, &mut |m| got.push((m, end)));
        let c = l.counts();
        assert_eq!((c.dropped, c.delivered), (0, n as u64));
        assert!(
            (c.retransmitted as f64 / n as f64 - 0.3).abs() < 0.05,
            "{c:?}"
        );
        // nothing overtakes a resent message
        let idx: Vec<u32> = got.iter().map(|x| x.0).collect();
        let inversions = idx.windows(2).filter(|w| w[0] > w[1]).count() as u64;
        assert_eq!(inversions, c.reordered - c.reorder_timeouts);
        // the message after a resent one waits for it (head-of-line)
        let mut d2 = Decider::new(spec, 9);
        let first_resent = (0..n).find(|_| d2.decide().retransmitted).unwrap();
        let pos = got.iter().position(|x| x.0 == first_resent).unwrap();
        let t_resent = got[pos].1;
        assert!(t_resent >= t0 + ms(first_resent as u64 + 105));
        assert!(got[pos + 1..].iter().all(|x| x.1 >= t_resent));
        assert!(
            LinkFaultConfig::parse("/team/status:loss=0.05,retransmit=100ms")
                .unwrap()
                .rules[0]
                .spec
                .retransmit
                .is_some_and(|r| r == ms(100))
        );
    }
}

//! [`WaitSet`]: one wake-up once every subscription of a set has received something.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Wakes one waiting thread once every subscription of a set has received something: a loop
/// that needs several inputs of a step ([`WaitSet::wait_all`]) sleeps through the first
/// arrivals and is woken once, by the last one, instead of once per message.
/// Up to 64 subscriptions ([`Subscription::wake_in`](super::Subscription::wake_in) gives each
/// its bit).
pub struct WaitSet {
    ready: AtomicU64,
    want: AtomicU64,
    next: AtomicU64,
    lock: Mutex<()>,
    cv: Condvar,
}

impl WaitSet {
    pub fn new() -> Arc<WaitSet> {
        Arc::new(WaitSet {
            ready: AtomicU64::new(0),
            want: AtomicU64::new(0),
            next: AtomicU64::new(0),
            lock: Mutex::new(()),
            cv: Condvar::new(),
        })
    }

    /// A push into a subscription of the set (its `bit`) arrived.
    pub(super) fn mark(&self, bit: u64) {
        let now = self.ready.fetch_or(bit, Ordering::SeqCst) | bit;
        let want = self.want.load(Ordering::SeqCst);
        if want != 0 && now & want == want {
            let _g = self.lock.lock().unwrap();
            self.cv.notify_all();
        }
    }

    /// Forgets what arrived so far (call before draining the queues, then wait).
    pub fn clear(&self) {
        self.ready.store(0, Ordering::SeqCst);
    }

    /// Bits of the subscriptions that received something since the last [`WaitSet::clear`].
    pub fn ready(&self) -> u64 {
        self.ready.load(Ordering::SeqCst)
    }

    /// Blocks until every subscription of `mask` received something since the last
    /// [`WaitSet::clear`], or `deadline`, or `stop()` (checked every `poll`). True when all
    /// arrived.
    pub fn wait_all(
        &self,
        mask: u64,
        deadline: Instant,
        poll: Duration,
        stop: impl Fn() -> bool,
    ) -> bool {
        let mut g = self.lock.lock().unwrap();
        self.want.store(mask, Ordering::SeqCst);
        let ok = loop {
            if self.ready.load(Ordering::SeqCst) & mask == mask {
                break true;
            }
            let now = Instant::now();
            if now >= deadline || stop() {
                break false;
            }
            let d = (deadline - now).min(poll);
            g = self.cv.wait_timeout(g, d).unwrap().0;
        };
        self.want.store(0, Ordering::SeqCst);
        ok
    }

    /// The next free bit, for a subscription joining the set; `None` once 64 are taken.
    pub(super) fn take_bit(&self) -> Option<u64> {
        let i = self.next.fetch_add(1, Ordering::Relaxed);
        (i < 64).then(|| 1u64 << i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pubsub::testing::{sub, text};

    #[test]
    fn wait_all_wakes_once_when_every_input_is_there() {
        let (a, sa) = sub(1);
        let (b, sb) = sub(2);
        let ws = WaitSet::new();
        let (ba, bb) = (a.wake_in(&ws).unwrap(), b.wake_in(&ws).unwrap());
        ws.clear();
        let far = Instant::now() + Duration::from_secs(10);
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(30));
            sa.push(text("a"));
            std::thread::sleep(Duration::from_millis(30));
            sb.push(text("b"));
        });
        let t0 = Instant::now();
        assert!(ws.wait_all(ba | bb, far, Duration::from_millis(5), || false));
        assert!(
            t0.elapsed() >= Duration::from_millis(55),
            "woke before the second input"
        );
        assert!(a.try_recv().is_some() && b.try_recv().is_some());
        t.join().unwrap();
        // deadline and stop
        ws.clear();
        let t0 = Instant::now();
        assert!(!ws.wait_all(
            ba,
            t0 + Duration::from_millis(20),
            Duration::from_millis(5),
            || false
        ));
        assert!(t0.elapsed() >= Duration::from_millis(20));
        assert!(!ws.wait_all(ba, far, Duration::from_millis(5), || true));
        // a subscription joins one set only
        assert!(a.wake_in(&ws).is_err());
    }

    #[test]
    fn a_wait_set_holds_64_subscriptions() {
        let ws = WaitSet::new();
        let subs: Vec<_> = (0..65).map(|i| sub(i).0).collect();
        for (i, s) in subs.iter().enumerate() {
            let r = s.wake_in(&ws);
            if i < 64 {
                assert_eq!(r.unwrap(), 1u64 << i);
            } else {
                let e = r.unwrap_err().to_string();
                assert!(e.contains("at most 64"), "{e}");
            }
        }
    }
}

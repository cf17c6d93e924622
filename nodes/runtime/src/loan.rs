//! Loaned (recycled) messages: steady-state publish -> receive -> publish cycles inside a
//! container allocate nothing.
//!
//! Each topic's in-memory bus owns a bounded, lock-free free list of messages (its *pool*).
//! Messages go round: a publisher takes one with [`Publisher::loan`](crate::Publisher::loan),
//! fills it in place, publishes it; the local bus moves it into the last subscription's queue
//! and makes the copies for the others by `clone_from` into pooled messages; each subscriber
//! hands the message back with [`Subscription::recycle`](crate::Subscription::recycle) when it
//! is done. Once every message in circulation has grown its strings and vectors to the sizes
//! the stream needs, nothing is allocated or freed any more (`coop_msgs` types implement a
//! field-wise `clone_from` that keeps capacities; `tests/loan.rs` counts 0 allocations over
//! 1000 cycles with 1 and 3 subscribers).
//!
//! ```no_run
//! # fn step(
//! #     node: &coop_runtime::NodeHandle,
//! #     names: &[String],
//! # ) -> Result<(), coop_runtime::RuntimeError> {
//! use coop_msgs::sensor_msgs::JointState;
//! use coop_runtime::qos;
//! let input = node.subscription::<JointState>("joint_states", qos::sensor_data())?;
//! let output = node.publisher::<JointState>("joint_command", qos::sensor_data())?;
//! loop {
//!     let Some(js) = input.recv_timeout(std::time::Duration::from_millis(100)) else { break };
//!     // Fill a loaned message: it holds an EARLIER message's contents (or is the default),
//!     // so every field is set, with clone_from / clear + extend (capacity reused).
//!     let mut cmd = output.loan();
//!     cmd.header.clone_from(&js.header);
//!     cmd.name.clone_from(&js.name); // no allocation once the names are there
//!     cmd.position.clear();
//!     cmd.position.extend(js.position.iter().map(|q| 0.5 * q));
//!     cmd.velocity.clear();
//!     cmd.effort.clear();
//!     output.publish(cmd)?;
//!     input.recycle(js); // back to the topic's pool: the next publish on it reuses it
//! }
//! # Ok(())
//! # }
//! ```
//!
//! A node that keeps its output message itself (built in place each step) publishes a copy
//! made in a loaned message with [`Publisher::publish_from`](crate::Publisher::publish_from).
//!
//! Rules and limits:
//! - A loaned message's contents are stale (an earlier message of the topic, from any
//!   publisher, or `T::default()` when the pool is empty): overwrite every field.
//! - The pool is bounded: max(8, 2 x the sum of the queue depths of the topic's subscriptions
//!   in this container), at most [`MAX_POOL`]. A message recycled into a full pool is dropped
//!   (its memory freed); an empty pool makes `loan` return `T::default()` (which then
//!   allocates while it is filled). The pool grows when subscriptions are added, never shrinks.
//! - The runtime recycles by itself: messages a keep-last queue evicts, the older messages
//!   [`Subscription::latest`](crate::Subscription::latest) skips, messages for a subscription
//!   that is gone, and /clock samples after the sim clock read them.
//! - A message a subscriber keeps (or drops) instead of recycling is simply gone from the
//!   cycle: correct, only the next loan allocates again.
//! - DDS: a subscription's messages from other containers come from rustdds's deserializer;
//!   recycling them into the local pool is fine (they feed local publishers' loans). A publish
//!   while a reader outside the container exists still goes to DDS by value (rustdds
//!   serialises and drops it: that path allocates, as before).
//! - The pool is lock-free (a bounded crossbeam array channel used as a queue); growing it
//!   (when a subscription is created) swaps it under a write lock that `loan`/`recycle`/
//!   `publish` take for reading.

use std::sync::{RwLock, RwLockReadGuard};

use crossbeam_channel::{Receiver, Sender, TrySendError};

/// Smallest pool of a topic.
pub const MIN_POOL: usize = 8;
/// Largest pool of a topic (a KeepAll queue counts as depth 1000).
pub const MAX_POOL: usize = 1024;

/// Pool size for subscriptions whose queue depths sum to `depth_sum`.
pub(crate) fn pool_size(depth_sum: usize) -> usize {
    depth_sum.saturating_mul(2).clamp(MIN_POOL, MAX_POOL)
}

struct Queue<T> {
    tx: Sender<T>,
    rx: Receiver<T>,
}

impl<T> Queue<T> {
    fn new(cap: usize) -> Self {
        let (tx, rx) = crossbeam_channel::bounded(cap);
        Queue { tx, rx }
    }

    fn capacity(&self) -> usize {
        self.tx.capacity().unwrap_or(0)
    }
}

/// One topic's free list of messages (per container, shared by its publishers and
/// subscriptions).
pub(crate) struct Pool<T> {
    q: RwLock<Queue<T>>,
}

impl<T: Send> Pool<T> {
    pub(crate) fn new() -> Self {
        Pool {
            q: RwLock::new(Queue::new(MIN_POOL)),
        }
    }

    fn read(&self) -> RwLockReadGuard<'_, Queue<T>> {
        self.q.read().unwrap_or_else(|e| e.into_inner())
    }

    /// A pooled message, if one is there.
    pub(crate) fn take(&self) -> Option<T> {
        self.read().rx.try_recv().ok()
    }

    /// Puts `m` back; false (and `m` dropped) when the pool is full.
    pub(crate) fn give(&self, m: T) -> bool {
        let r = self.read().tx.try_send(m);
        match r {
            Ok(()) => true,
            Err(TrySendError::Full(m)) | Err(TrySendError::Disconnected(m)) => {
                drop(m);
                false
            }
        }
    }

    /// A copy of `m`: a pooled message overwritten with `clone_from` (no allocation when its
    /// capacities suffice), else `m.clone()`.
    pub(crate) fn copy_of(&self, m: &T) -> T
    where
        T: Clone,
    {
        match self.take() {
            Some(mut c) => {
                c.clone_from(m);
                c
            }
            None => m.clone(),
        }
    }

    /// Grows the pool to hold `cap` messages (keeps what it holds; never shrinks).
    pub(crate) fn reserve(&self, cap: usize) {
        let mut q = self.q.write().unwrap_or_else(|e| e.into_inner());
        if cap <= q.capacity() {
            return;
        }
        let bigger = Queue::new(cap);
        while let Ok(m) = q.rx.try_recv() {
            let _ = bigger.tx.try_send(m);
        }
        *q = bigger;
    }

    /// Messages in the pool now.
    pub(crate) fn len(&self) -> usize {
        self.read().rx.len()
    }

    /// Messages the pool can hold.
    pub(crate) fn capacity(&self) -> usize {
        self.read().capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pool_size_is_twice_the_depths_between_the_bounds() {
        assert_eq!(pool_size(0), MIN_POOL);
        assert_eq!(pool_size(3), MIN_POOL);
        assert_eq!(pool_size(5 + 10), 30);
        assert_eq!(pool_size(3 * 1000), MAX_POOL);
        assert_eq!(pool_size(usize::MAX), MAX_POOL);
    }

    #[test]
    fn a_full_pool_drops_and_an_empty_one_gives_nothing() {
        let p = Pool::<Vec<u8>>::new();
        assert_eq!(p.capacity(), MIN_POOL);
        assert!(p.take().is_none());
        for i in 0..MIN_POOL {
            assert!(p.give(vec![i as u8]));
        }
        assert!(!p.give(vec![99]), "full: dropped");
        assert_eq!(p.len(), MIN_POOL);
        // first in, first out
        assert_eq!(p.take(), Some(vec![0]));
        assert_eq!(p.len(), MIN_POOL - 1);
    }

    #[test]
    fn reserve_grows_and_keeps_the_messages() {
        let p = Pool::<String>::new();
        for i in 0..5 {
            assert!(p.give(format!("m{i}")));
        }
        p.reserve(20);
        assert_eq!(p.capacity(), 20);
        assert_eq!(p.len(), 5);
        p.reserve(10); // never shrinks
        assert_eq!(p.capacity(), 20);
        for i in 5..20 {
            assert!(p.give(format!("m{i}")));
        }
        assert!(!p.give("x".into()));
        let got: Vec<String> = std::iter::from_fn(|| p.take()).collect();
        assert_eq!(got, (0..20).map(|i| format!("m{i}")).collect::<Vec<_>>());
    }

    #[test]
    fn copy_of_reuses_a_pooled_message() {
        let p = Pool::<Vec<f64>>::new();
        let big = Vec::with_capacity(64);
        let ptr = big.as_ptr();
        assert!(p.give(big));
        let c = p.copy_of(&vec![1.0, 2.0, 3.0]);
        assert_eq!(c, [1.0, 2.0, 3.0]);
        assert_eq!(c.as_ptr(), ptr, "the pooled vector's buffer was reused");
        assert!(c.capacity() >= 64);
        // empty pool: a plain clone
        assert_eq!(p.copy_of(&vec![4.0]), [4.0]);
    }
}

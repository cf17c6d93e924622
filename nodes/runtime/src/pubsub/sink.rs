//! The sending end of one subscription's queue: keep-last overflow, the topic's pool for
//! evicted messages, the wait-set bit and the node's wake-up signalled by every push. Every
//! path into a subscription (the local bus, the DDS fan-out, link faults) pushes through one.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use crossbeam_channel::{Receiver, Sender, TrySendError};

use super::batch::{batch_defer, batch_open, Flush};
use super::wait_set::WaitSet;
use crate::loan::Pool;

/// A callback that consumes messages instead of the queue (the runtime's /clock).
pub(crate) type Tap<T> = Arc<dyn Fn(&T) + Send + Sync>;

/// Sending end into one subscription's queue, with keep-last overflow. Cheap to clone (one
/// `Arc`): the local bus, the pump and link faults share one.
pub(crate) struct Sink<T> {
    inner: Arc<SinkInner<T>>,
}

struct SinkInner<T> {
    tap: Option<Tap<T>>,
    tx: Sender<T>,
    rx: Receiver<T>,
    alive: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    /// The node that owns the subscription (a [`Batch`](super::Batch) wakes each node once).
    owner: usize,
    /// Set by [`Subscription::wake_in`](super::Subscription::wake_in): a push also marks this
    /// bit of the wait set.
    wait: OnceLock<(Arc<WaitSet>, u64)>,
    /// A message held back by the [`Batch`](super::Batch) open on the pushing thread.
    pending: Mutex<Option<T>>,
    /// The topic's message pool (set when attached to the local bus): evicted and
    /// recycled messages go back there.
    pool: OnceLock<Arc<Pool<T>>>,
    /// The owning node's wake-up (its executor sleeps on it): signalled by every push.
    notify: Arc<crate::executor::Notify>,
}

impl<T> Sink<T> {
    /// The sink of a new subscription: pushes into `tx` (evicting from `rx`, the same channel,
    /// when full), or into `tap` instead when there is one.
    pub(super) fn new(
        tap: Option<Tap<T>>,
        tx: Sender<T>,
        rx: Receiver<T>,
        alive: Arc<AtomicBool>,
        dropped: Arc<AtomicU64>,
        owner: usize,
        notify: Arc<crate::executor::Notify>,
    ) -> Sink<T> {
        Sink {
            inner: Arc::new(SinkInner {
                tap,
                tx,
                rx,
                alive,
                dropped,
                owner,
                wait: OnceLock::new(),
                pending: Mutex::new(None),
                pool: OnceLock::new(),
                notify,
            }),
        }
    }

    /// The queue's depth.
    pub(super) fn capacity(&self) -> usize {
        self.inner.tx.capacity().unwrap_or(1)
    }

    /// Gives the sink its topic's pool (once; later calls change nothing).
    pub(super) fn set_pool(&self, pool: Arc<Pool<T>>) {
        let _ = self.inner.pool.set(pool);
    }

    /// Makes every push also mark `bit` of `set`. False if the sink is in a set already.
    pub(super) fn set_wait(&self, set: Arc<WaitSet>, bit: u64) -> bool {
        self.inner.wait.set((set, bit)).is_ok()
    }
}

impl<T: Send> Sink<T> {
    /// Gives `m` to the topic's pool (dropped when there is none or it is full).
    pub(super) fn recycle(&self, m: T) -> bool {
        self.inner.recycle(m)
    }
}

impl<T: Send + 'static> Sink<T> {
    /// False once the subscription is dropped.
    pub(crate) fn is_alive(&self) -> bool {
        self.inner.alive.load(Ordering::Acquire)
    }

    /// Pushes, dropping the oldest when full. False if the subscription is gone. Inside a
    /// [`Batch`](super::Batch) of this thread the message waits (in the sink, no allocation)
    /// until the batch ends, when every node's messages are handed over back to back.
    pub(crate) fn push(&self, m: T) -> bool {
        let s = &*self.inner;
        if !s.alive.load(Ordering::Acquire) {
            s.recycle(m);
            return false;
        }
        if let Some(tap) = &s.tap {
            tap(&m);
            s.recycle(m);
            return true;
        }
        if batch_open() {
            let mut slot = s.pending.lock().unwrap();
            let earlier = slot.replace(m);
            drop(slot);
            match earlier {
                // A second message of the batch for this sink: the first one goes now.
                Some(e) => return s.push_now(e),
                None => {
                    let me: Arc<dyn Flush> = self.inner.clone();
                    batch_defer(me);
                }
            }
            return true;
        }
        s.push_now(m)
    }
}

impl<T: Send> SinkInner<T> {
    fn push_now(&self, m: T) -> bool {
        match self.tx.try_send(m) {
            Ok(()) => {}
            Err(TrySendError::Full(m)) => {
                if let Ok(old) = self.rx.try_recv() {
                    self.recycle(old);
                }
                self.dropped.fetch_add(1, Ordering::Relaxed);
                if let Err(TrySendError::Full(m)) = self.tx.try_send(m) {
                    self.recycle(m);
                }
            }
            Err(TrySendError::Disconnected(_)) => return false,
        }
        if let Some((ws, bit)) = self.wait.get() {
            ws.mark(*bit);
        }
        self.notify.notify();
        true
    }
}

impl<T: Send> SinkInner<T> {
    /// Gives `m` to the topic's pool (dropped when there is none or it is full).
    fn recycle(&self, m: T) -> bool {
        match self.pool.get() {
            Some(p) => p.give(m),
            None => false,
        }
    }
}

impl<T> Clone for Sink<T> {
    fn clone(&self) -> Self {
        Sink {
            inner: Arc::clone(&self.inner),
        }
    }
}

/// A sink with a message held back by a [`Batch`](super::Batch) hands it over when the batch ends.
impl<T: Send> Flush for SinkInner<T> {
    fn owner(&self) -> usize {
        self.owner
    }
    fn flush(&self) {
        let m = self.pending.lock().unwrap().take();
        if let Some(m) = m {
            self.push_now(m);
        }
    }
}

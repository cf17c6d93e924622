//! [`Subscription`]: the receiving end of one subscription's queue, fed by its [`Sink`].

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, TryRecvError};

use super::fanout::DdsFanout;
use super::sink::{Sink, Tap};
use super::wait_set::WaitSet;
use crate::errors::RuntimeError;
use crate::message::Message;
use crate::qos::QosProfile;

/// A subscription: a bounded (QoS depth, keep-last) queue of messages.
pub struct Subscription<T: Message> {
    rx: Receiver<T>,
    alive: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    topic: String,
    sink: Sink<T>,
    /// The topic's shared DDS reader and this subscription's member id in it.
    dds: Option<(Arc<DdsFanout<T>>, u64)>,
}

impl<T: Message> Subscription<T> {
    /// Makes every message of this subscription (in memory or from DDS) also mark its bit in
    /// `set`, so a loop can sleep in [`WaitSet::wait_all`] until all of its inputs arrived.
    /// Returns the bit; an error if the subscription is already in a set or the set is full.
    pub fn wake_in(&self, set: &Arc<WaitSet>) -> Result<u64, RuntimeError> {
        let full = || RuntimeError::Topic {
            topic: self.topic.clone(),
            reason: "a wait set holds at most 64 subscriptions, a subscription joins one".into(),
        };
        let bit = set.take_bit().ok_or_else(full)?;
        if !self.sink.set_wait(Arc::clone(set), bit) {
            return Err(full());
        }
        Ok(bit)
    }

    /// Next message if one is queued (never blocks).
    pub fn try_recv(&self) -> Option<T> {
        match self.rx.try_recv() {
            Ok(m) => Some(m),
            Err(TryRecvError::Empty) | Err(TryRecvError::Disconnected) => None,
        }
    }

    /// Waits up to `timeout` for a message.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<T> {
        match self.rx.recv_timeout(timeout) {
            Ok(m) => Some(m),
            Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => None,
        }
    }

    /// Waits until `deadline` for a message.
    pub fn recv_deadline(&self, deadline: Instant) -> Option<T> {
        self.rx.recv_deadline(deadline).ok()
    }

    /// The newest queued message; older ones go back to the topic's pool (for state topics).
    pub fn latest(&self) -> Option<T> {
        let mut last = None;
        while let Ok(m) = self.rx.try_recv() {
            if let Some(older) = last.replace(m) {
                self.sink.recycle(older);
            }
        }
        last
    }

    /// Gives a received message back to its topic's pool, for the next
    /// [`Publisher::loan`] (or a copy to another subscriber) on this topic in this container
    /// to reuse ([`crate::loan`]). A message from DDS may be recycled too. False when the pool
    /// is full: the message is dropped (freed).
    pub fn recycle(&self, msg: T) -> bool {
        self.sink.recycle(msg)
    }

    /// The channel, for `crossbeam_channel::select!` over several inputs.
    pub fn receiver(&self) -> &Receiver<T> {
        &self.rx
    }

    /// Messages dropped because the queue was full (keep-last).
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Samples the DDS reader feeding this subscription took from other participants so far.
    /// One reader serves every volatile subscription of the topic in the container (each
    /// sample is taken and deserialized once, then copied to each), so this counts the
    /// topic's samples, not this subscription's.
    pub fn dds_samples_taken(&self) -> u64 {
        self.dds.as_ref().map_or(0, |(f, _)| f.taken())
    }

    pub(crate) fn set_dds(&mut self, fanout: Arc<DdsFanout<T>>, id: u64) {
        self.dds = Some((fanout, id));
    }
}

impl<T: Message> Drop for Subscription<T> {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Release);
        if let Some((f, id)) = self.dds.take() {
            f.leave(id);
        }
    }
}

/// Makes a subscription and the sink that feeds it. `owner` identifies the node (a
/// [`Batch`](super::Batch) hands each node its messages together); every push signals `notify`.
pub(crate) fn make_subscription<T: Message>(
    topic: &str,
    qos: &QosProfile,
    tap: Option<Tap<T>>,
    owner: usize,
    notify: Arc<crate::executor::Notify>,
) -> (Subscription<T>, Sink<T>) {
    let (tx, rx) = crossbeam_channel::bounded(crate::qos::depth(qos));
    let alive = Arc::new(AtomicBool::new(true));
    let dropped = Arc::new(AtomicU64::new(0));
    let sink = Sink::new(
        tap,
        tx,
        rx.clone(),
        Arc::clone(&alive),
        Arc::clone(&dropped),
        owner,
        notify,
    );
    (
        Subscription {
            rx,
            alive,
            dropped,
            topic: topic.to_string(),
            sink: sink.clone(),
            dds: None,
        },
        sink,
    )
}

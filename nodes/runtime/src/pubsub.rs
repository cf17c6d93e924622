//! Publishers and subscriptions. A subscription is a bounded channel (keep-last: the
//! oldest message is dropped when full) fed by two paths:
//! - DDS: the container's pump takes samples of remote writers (samples of writers of this
//!   container's own participant are skipped: they came in memory already);
//! - in memory: a publisher of the same container and topic clones the message straight
//!   into the channel, no serialisation.
//!
//! Every message thus wakes a waiting loop exactly once; `crossbeam_channel::select!` over
//! several [`Subscription::receiver`]s and [`crate::Shutdown::receiver`] with a timeout is
//! how a node loop blocks on several inputs.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TryRecvError, TrySendError};
use ros2_client::dds::rustdds::mio1::event::Source;
use ros2_client::qos::Durability;
use ros2_client::Gid;

use crate::errors::RuntimeError;
use crate::message::Message;
use crate::pump::PumpItem;
use crate::qos::QosProfile;

/// A callback that consumes messages instead of the queue (the runtime's /clock).
pub(crate) type Tap<T> = Arc<dyn Fn(&T) + Send + Sync>;

/// Sending end into one subscription's queue, with keep-last overflow.
pub(crate) struct Sink<T> {
    tap: Option<Tap<T>>,
    tx: Sender<T>,
    rx: Receiver<T>,
    alive: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
}

impl<T> Sink<T> {
    /// False once the subscription is dropped.
    pub(crate) fn is_alive(&self) -> bool {
        self.alive.load(Ordering::Acquire)
    }

    /// Pushes, dropping the oldest when full. False if the subscription is gone.
    pub(crate) fn push(&self, m: T) -> bool {
        if !self.alive.load(Ordering::Acquire) {
            return false;
        }
        if let Some(tap) = &self.tap {
            tap(&m);
            return true;
        }
        match self.tx.try_send(m) {
            Ok(()) => {}
            Err(TrySendError::Full(m)) => {
                let _ = self.rx.try_recv();
                self.dropped.fetch_add(1, Ordering::Relaxed);
                let _ = self.tx.try_send(m);
            }
            Err(TrySendError::Disconnected(_)) => return false,
        }
        true
    }
}

impl<T> Clone for Sink<T> {
    fn clone(&self) -> Self {
        Sink {
            tap: self.tap.clone(),
            tx: self.tx.clone(),
            rx: self.rx.clone(),
            alive: Arc::clone(&self.alive),
            dropped: Arc::clone(&self.dropped),
        }
    }
}

/// In-memory fan-out of one topic inside a container.
pub(crate) struct LocalBus<T> {
    sinks: RwLock<Vec<Sink<T>>>,
    /// Last message of a transient-local publisher, for late local subscribers.
    latched: Mutex<Option<T>>,
}

impl<T: Clone> LocalBus<T> {
    fn new() -> Self {
        LocalBus {
            sinks: RwLock::new(vec![]),
            latched: Mutex::new(None),
        }
    }

    fn add_sink(&self, sink: Sink<T>, transient_local: bool) {
        if transient_local {
            if let Some(m) = self.latched.lock().unwrap().clone() {
                sink.push(m);
            }
        }
        self.sinks.write().unwrap().push(sink);
    }

    /// Delivers clones to every live local subscription; returns how many.
    fn deliver(&self, msg: &T) -> usize {
        let sinks = self.sinks.read().unwrap();
        let mut dead = false;
        let mut n = 0;
        for s in sinks.iter() {
            if s.push(msg.clone()) {
                n += 1;
            } else {
                dead = true;
            }
        }
        drop(sinks);
        if dead {
            self.sinks
                .write()
                .unwrap()
                .retain(|s| s.alive.load(Ordering::Acquire));
        }
        n
    }
}

/// A type-erased bus with its Rust type and ROS type name.
type BusEntry = (TypeId, &'static str, Arc<dyn Any + Send + Sync>);

/// Per-container registry of local buses: topic -> (Rust type, ROS type, bus).
#[derive(Default)]
pub(crate) struct LocalRegistry {
    buses: Mutex<HashMap<String, BusEntry>>,
}

impl LocalRegistry {
    pub(crate) fn bus<T: Message>(&self, topic: &str) -> Result<Arc<LocalBus<T>>, RuntimeError> {
        let mut b = self.buses.lock().unwrap();
        let entry = b.entry(topic.to_string()).or_insert_with(|| {
            (
                TypeId::of::<T>(),
                T::type_name(),
                Arc::new(LocalBus::<T>::new()) as Arc<dyn Any + Send + Sync>,
            )
        });
        if entry.0 != TypeId::of::<T>() {
            return Err(RuntimeError::Topic {
                topic: topic.to_string(),
                reason: format!(
                    "already used in this container with type {} (a different Rust type than {} asked for now)",
                    entry.1,
                    T::type_name()
                ),
            });
        }
        Ok(Arc::clone(&entry.2)
            .downcast::<LocalBus<T>>()
            .expect("type id checked"))
    }
}

/// A publisher: in memory to subscriptions of the same container, on DDS to everyone else.
pub struct Publisher<T: Message> {
    pub(crate) dds: ros2_client::Publisher<T>,
    pub(crate) bus: Arc<LocalBus<T>>,
    pub(crate) topic: String,
    pub(crate) transient_local: bool,
    /// True while a reader outside this container's participant exists on the topic.
    pub(crate) remote: Arc<AtomicBool>,
}

impl<T: Message> Publisher<T> {
    /// Publishes a message. Local subscriptions get a clone each, synchronously; DDS gets
    /// the original when a reader outside the container exists (always for transient-local
    /// publishers, whose history late joiners need).
    pub fn publish(&self, msg: T) -> Result<(), RuntimeError> {
        if self.transient_local {
            *self.bus.latched.lock().unwrap() = Some(msg.clone());
        }
        self.bus.deliver(&msg);
        if !self.transient_local && !self.remote.load(Ordering::Acquire) {
            return Ok(());
        }
        self.dds.publish(msg).map_err(|e| RuntimeError::Topic {
            topic: self.topic.clone(),
            reason: format!("DDS write failed: {e}"),
        })
    }

    /// The resolved topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Is a reader outside this container known (DDS discovery, polled every 100 ms)?
    pub fn has_remote_subscribers(&self) -> bool {
        self.remote.load(Ordering::Acquire)
    }

    /// Number of in-memory subscriptions currently attached.
    pub fn local_subscription_count(&self) -> usize {
        self.bus
            .sinks
            .read()
            .unwrap()
            .iter()
            .filter(|s| s.alive.load(Ordering::Acquire))
            .count()
    }
}

/// A subscription: a bounded (QoS depth, keep-last) queue of messages.
pub struct Subscription<T: Message> {
    rx: Receiver<T>,
    alive: Arc<AtomicBool>,
    dropped: Arc<AtomicU64>,
    topic: String,
}

impl<T: Message> Subscription<T> {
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

    /// The newest queued message, dropping older ones (for state topics).
    pub fn latest(&self) -> Option<T> {
        let mut last = None;
        while let Ok(m) = self.rx.try_recv() {
            last = Some(m);
        }
        last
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
}

impl<T: Message> Drop for Subscription<T> {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Release);
    }
}

/// Makes a subscription and the sink that feeds it.
pub(crate) fn make_subscription<T: Message>(
    topic: &str,
    qos: &QosProfile,
    tap: Option<Tap<T>>,
) -> (Subscription<T>, Sink<T>) {
    let (tx, rx) = crossbeam_channel::bounded(crate::qos::depth(qos));
    let alive = Arc::new(AtomicBool::new(true));
    let dropped = Arc::new(AtomicU64::new(0));
    let sink = Sink {
        tap,
        tx,
        rx: rx.clone(),
        alive: Arc::clone(&alive),
        dropped: Arc::clone(&dropped),
    };
    (
        Subscription {
            rx,
            alive,
            dropped,
            topic: topic.to_string(),
        },
        sink,
    )
}

pub(crate) fn attach_local<T: Message>(bus: &LocalBus<T>, sink: Sink<T>, qos: &QosProfile) {
    bus.add_sink(sink, qos.durability == Durability::TransientLocal);
}

/// The pump's side of a subscription: DDS reader -> queue.
pub(crate) struct DdsSubItem<T: Message> {
    pub(crate) reader: ros2_client::Subscription<T>,
    pub(crate) sink: Sink<T>,
    /// GUID prefix of this container's participant (first 12 bytes of a Gid).
    pub(crate) own_prefix: [u8; 12],
    pub(crate) topic: String,
    /// Link faults of this subscription (`crate::link_faults`), if a rule matches its topic.
    pub(crate) faults: Option<Arc<crate::link_faults::FaultLine<T>>>,
}

pub(crate) fn prefix_of(g: Gid) -> [u8; 12] {
    let mut p = [0u8; 12];
    p.copy_from_slice(&g.as_bytes()[..12]);
    p
}

impl<T: Message> PumpItem for DdsSubItem<T> {
    fn source(&mut self) -> &mut dyn Source {
        &mut self.reader
    }

    fn on_ready(&mut self) -> bool {
        let mut errors = 0;
        loop {
            match self.reader.take() {
                Ok(Some((msg, info))) => {
                    if prefix_of(info.publisher_gid()) == self.own_prefix {
                        continue; // came in memory
                    }
                    let alive = match &self.faults {
                        Some(f) => f.admit(msg),
                        None => self.sink.push(msg),
                    };
                    if !alive {
                        return false;
                    }
                }
                Ok(None) => return self.sink.alive.load(Ordering::Acquire),
                Err(e) => {
                    eprintln!(
                        "coop_runtime: {}: dropped a sample that failed to deserialize: {e:?}",
                        self.topic
                    );
                    errors += 1;
                    if errors > 64 {
                        return true;
                    }
                }
            }
        }
    }
}

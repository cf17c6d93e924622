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
//!
//! Loaned messages ([`crate::loan`]): [`Publisher::loan`] takes a message from the topic's
//! pool, [`Subscription::recycle`] gives a received one back; the local bus copies for the
//! 2nd..Nth subscriber by `clone_from` into pooled messages. Steady-state cycles allocate
//! nothing.

use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock, RwLock};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TryRecvError, TrySendError};
use ros2_client::dds::rustdds::mio1::{self, event::Source, Interest};
use ros2_client::qos::Durability;
use ros2_client::Gid;

use crate::errors::RuntimeError;
use crate::loan::{pool_size, Pool};
use crate::message::Message;
use crate::pump::PumpItem;
use crate::qos::QosProfile;
use crate::record_tap::{RecordHub, TopicTap};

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
    /// The node that owns the subscription (a [`Batch`] wakes each node once).
    owner: usize,
    /// Set by [`Subscription::wake_in`]: a push also marks this bit of the wait set.
    wait: OnceLock<(Arc<WaitSet>, u64)>,
    /// A message held back by the [`Batch`] open on the pushing thread.
    pending: Mutex<Option<T>>,
    /// The topic's message pool (set when attached to the local bus): evicted and
    /// recycled messages go back there.
    pool: OnceLock<Arc<Pool<T>>>,
    /// The owning node's wake-up (its executor sleeps on it): signalled by every push.
    notify: Arc<crate::executor::Notify>,
}

impl<T: Send + 'static> Sink<T> {
    /// False once the subscription is dropped.
    pub(crate) fn is_alive(&self) -> bool {
        self.inner.alive.load(Ordering::Acquire)
    }

    /// Pushes, dropping the oldest when full. False if the subscription is gone. Inside a
    /// [`Batch`] of this thread the message waits (in the sink, no allocation) until the batch
    /// ends, when every node's messages are handed over back to back.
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

/// What a [`Batch`] holds back: a sink with a pending message.
trait Flush: Send + Sync {
    fn owner(&self) -> usize;
    fn flush(&self);
}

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

struct BatchState {
    depth: usize,
    pending: Vec<Arc<dyn Flush>>,
}

thread_local! {
    static BATCH: RefCell<BatchState> = RefCell::new(BatchState {
        depth: 0,
        pending: Vec::with_capacity(64),
    });
}

fn batch_open() -> bool {
    BATCH.with(|b| b.borrow().depth > 0)
}

fn batch_defer(f: Arc<dyn Flush>) {
    BATCH.with(|b| b.borrow_mut().pending.push(f));
}

/// Publishes of this thread held back until the guard drops, then handed to the in-memory
/// subscriptions grouped by receiving node (first node first, in publish order within a
/// node). A node thread blocked in `select!` is woken when its first input lands; handing
/// all of its inputs over back to back means it finds them all on that one wake instead of
/// being woken again for each (a step's outputs of the sim: joint states, wrenches, clock...).
/// DDS writes are not held back. Nested batches flush when the outermost ends. A second
/// message for the same subscription inside one batch sends the first one at once (order
/// kept). Costs no allocation once the thread's list has grown to its batch size.
///
/// ```no_run
/// # fn f(a: &coop_runtime::Publisher<coop_msgs::std_msgs::String>, m: coop_msgs::std_msgs::String) {
/// let _batch = coop_runtime::Batch::begin();
/// a.publish(m.clone()).unwrap();
/// a.publish(m).unwrap();
/// // dropped here: every local subscriber gets its messages now
/// # }
/// ```
pub struct Batch {
    _not_send: std::marker::PhantomData<*const ()>,
}

impl Batch {
    /// Opens a batch on the calling thread.
    pub fn begin() -> Batch {
        BATCH.with(|b| b.borrow_mut().depth += 1);
        Batch {
            _not_send: std::marker::PhantomData,
        }
    }

    /// Runs `f` inside a batch.
    pub fn run<R>(f: impl FnOnce() -> R) -> R {
        let _b = Batch::begin();
        f()
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        BATCH.with(|b| {
            let mut st = b.borrow_mut();
            st.depth -= 1;
            if st.depth > 0 {
                return;
            }
            // Group by owner, in order of first appearance (n is a few dozen: quadratic is fine
            // and needs no allocation).
            let p = &st.pending;
            for i in 0..p.len() {
                let owner = p[i].owner();
                if p[..i].iter().any(|e| e.owner() == owner) {
                    continue; // its group went with its first entry
                }
                for e in &p[i..] {
                    if e.owner() == owner {
                        e.flush();
                    }
                }
            }
            st.pending.clear();
        });
    }
}

/// Wakes one waiting thread once every subscription of a set has received something: a loop
/// that needs several inputs of a step ([`WaitSet::wait_all`]) sleeps through the first
/// arrivals and is woken once, by the last one, instead of once per message.
/// Up to 64 subscriptions ([`Subscription::wake_in`] gives each its bit).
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

    fn mark(&self, bit: u64) {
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

    fn take_bit(&self) -> Option<u64> {
        let i = self.next.fetch_add(1, Ordering::Relaxed);
        (i < 64).then(|| 1u64 << i)
    }
}

/// In-memory fan-out of one topic inside a container.
pub(crate) struct LocalBus<T> {
    sinks: RwLock<Vec<Sink<T>>>,
    /// Last message of a transient-local publisher, for late local subscribers.
    latched: Mutex<Option<T>>,
    /// Free list of messages ([`crate::loan`]).
    pool: Arc<Pool<T>>,
    /// The container's recording tap of this topic ([`crate::record_tap`]), once a publisher
    /// of a selected topic exists.
    pub(crate) record: OnceLock<Arc<TopicTap<T>>>,
}

impl<T: Clone + Send + 'static> LocalBus<T> {
    fn new() -> Self {
        LocalBus {
            sinks: RwLock::new(vec![]),
            latched: Mutex::new(None),
            pool: Arc::new(Pool::new()),
            record: OnceLock::new(),
        }
    }

    /// The topic's message pool.
    pub(crate) fn pool(&self) -> Arc<Pool<T>> {
        Arc::clone(&self.pool)
    }

    fn add_sink(&self, sink: Sink<T>, transient_local: bool) {
        let _ = sink.inner.pool.set(Arc::clone(&self.pool));
        if transient_local {
            let m = self
                .latched
                .lock()
                .unwrap()
                .as_ref()
                .map(|l| self.pool.copy_of(l));
            if let Some(m) = m {
                sink.push(m);
            }
        }
        let mut sinks = self.sinks.write().unwrap();
        sinks.push(sink);
        let depths = sinks
            .iter()
            .filter(|s| s.is_alive())
            .map(|s| s.inner.tx.capacity().unwrap_or(1))
            .sum();
        drop(sinks);
        self.pool.reserve(pool_size(depths));
    }

    /// Delivers copies (`clone_from` into pooled messages) to every live local subscription;
    /// returns how many.
    fn deliver(&self, msg: &T) -> usize {
        let sinks = self.sinks.read().unwrap();
        let n = sinks
            .iter()
            .filter(|s| s.is_alive() && s.push(self.pool.copy_of(msg)))
            .count();
        let dead = n < sinks.len();
        drop(sinks);
        self.prune(dead);
        n
    }

    /// Delivers `msg` itself to the last local subscription and copies (`clone_from` into
    /// pooled messages) to the others. With no subscription `msg` goes back to the pool.
    fn deliver_owned(&self, msg: T) -> usize {
        let sinks = self.sinks.read().unwrap();
        let Some((last, rest)) = sinks.split_last() else {
            drop(sinks);
            self.pool.give(msg);
            return 0;
        };
        let mut n = rest
            .iter()
            .filter(|s| s.is_alive() && s.push(self.pool.copy_of(&msg)))
            .count();
        n += usize::from(last.push(msg));
        let dead = n < sinks.len();
        drop(sinks);
        self.prune(dead);
        n
    }

    fn prune(&self, dead: bool) {
        if dead {
            self.sinks.write().unwrap().retain(|s| s.is_alive());
        }
    }
}

/// A type-erased bus with its Rust type and ROS type name.
type BusEntry = (TypeId, &'static str, Arc<dyn Any + Send + Sync>);

/// Per-container registry of local buses: topic -> (Rust type, ROS type, bus).
#[derive(Default)]
pub(crate) struct LocalRegistry {
    buses: Mutex<HashMap<String, BusEntry>>,
    /// Topic -> its shared DDS reader ([`DdsFanout`]); the type is the topic's bus's.
    fanouts: Mutex<HashMap<String, Arc<dyn Any + Send + Sync>>>,
    /// The recording tap ([`crate::record_tap`]), when a recorder runs in the container.
    recorder: OnceLock<Arc<RecordHub>>,
}

impl LocalRegistry {
    /// Joins `m` to the topic's shared DDS reader (`shared`: volatile subscriptions), else
    /// starts a fan-out (stored for the next subscription when `shared`). Returns the fan-out,
    /// the member id, and whether it is new (the caller hands new ones to the pump).
    pub(crate) fn join_fanout<T: Message>(
        &self,
        topic: &str,
        shared: bool,
        own_prefix: [u8; 12],
        pool: Arc<Pool<T>>,
        m: NewMember<T>,
    ) -> (Arc<DdsFanout<T>>, u64, bool) {
        let mut m = Box::new(m);
        let mut map = self.fanouts.lock().unwrap();
        if shared {
            let existing = map
                .get(topic)
                .and_then(|a| Arc::clone(a).downcast::<DdsFanout<T>>().ok());
            if let Some(f) = existing {
                match f.join(m) {
                    Ok(id) => return (f, id, false),
                    Err(back) => m = back,
                }
            }
        }
        let f = DdsFanout::new(topic, own_prefix, pool, *m);
        if shared {
            map.insert(
                topic.to_string(),
                Arc::clone(&f) as Arc<dyn Any + Send + Sync>,
            );
        }
        (f, 0, true)
    }

    /// Installs the container's recording tap; false if one is installed already.
    pub(crate) fn install_recorder(&self, hub: Arc<RecordHub>) -> bool {
        self.recorder.set(hub).is_ok()
    }

    /// Gives a new publisher's bus its recording tap when the recorder selects the topic.
    pub(crate) fn tap_publisher<T: Message>(
        &self,
        topic: &str,
        qos: &QosProfile,
        bus: &LocalBus<T>,
    ) {
        let Some(hub) = self.recorder.get() else {
            return;
        };
        if !hub.selects(topic) {
            return;
        }
        let tap = hub.tap_for(topic, qos, bus.record.get());
        let _ = bus.record.set(tap);
    }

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
        if let Some(tap) = self.bus.record.get() {
            tap.push(&msg);
        }
        if self.transient_local {
            let mut latched = self.bus.latched.lock().unwrap();
            match &mut *latched {
                Some(l) => l.clone_from(&msg),
                None => *latched = Some(msg.clone()),
            }
        }
        if !self.transient_local && !self.remote.load(Ordering::Acquire) {
            self.bus.deliver_owned(msg);
            return Ok(());
        }
        self.bus.deliver(&msg);
        self.dds.publish(msg).map_err(|e| RuntimeError::Topic {
            topic: self.topic.clone(),
            reason: format!("DDS write failed: {e}"),
        })
    }

    /// A message to fill and [`Publisher::publish`]: one from the topic's pool
    /// ([`crate::loan`]), else `T::default()`. Its contents are an earlier message's: set every
    /// field (`clone_from`, `clear` + `extend`, so the capacity is reused).
    pub fn loan(&self) -> T
    where
        T: Default,
    {
        self.bus.pool.take().unwrap_or_default()
    }

    /// Publishes a copy of `msg` made in a loaned message (`clone_from`: no allocation once
    /// the pool's messages have `msg`'s sizes), for a node that keeps its output message.
    pub fn publish_from(&self, msg: &T) -> Result<(), RuntimeError> {
        self.publish(self.bus.pool.copy_of(msg))
    }

    /// Messages in the topic's pool now, and how many it can hold ([`crate::loan`]).
    pub fn pool_status(&self) -> (usize, usize) {
        (self.bus.pool.len(), self.bus.pool.capacity())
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
            .filter(|s| s.is_alive())
            .count()
    }
}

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
        self.sink
            .inner
            .wait
            .set((Arc::clone(set), bit))
            .map_err(|_| full())?;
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
                self.sink.inner.recycle(older);
            }
        }
        last
    }

    /// Gives a received message back to its topic's pool, for the next
    /// [`Publisher::loan`] (or a copy to another subscriber) on this topic in this container
    /// to reuse ([`crate::loan`]). A message from DDS may be recycled too. False when the pool
    /// is full: the message is dropped (freed).
    pub fn recycle(&self, msg: T) -> bool {
        self.sink.inner.recycle(msg)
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
/// [`Batch`] hands each node its messages together); every push signals `notify`.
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
    let sink = Sink {
        inner: Arc::new(SinkInner {
            tap,
            tx,
            rx: rx.clone(),
            alive: Arc::clone(&alive),
            dropped: Arc::clone(&dropped),
            owner,
            wait: OnceLock::new(),
            pending: Mutex::new(None),
            pool: OnceLock::new(),
            notify,
        }),
    };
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

pub(crate) fn attach_local<T: Message>(bus: &LocalBus<T>, sink: Sink<T>, qos: &QosProfile) {
    bus.add_sink(sink, qos.durability == Durability::TransientLocal);
}

/// How strong a subscription's QoS is for sharing a DDS reader: reliable beats best effort,
/// then the deeper history. The shared reader is the strongest subscription's.
fn qos_rank(qos: &QosProfile) -> u64 {
    let reliable = matches!(
        qos.reliability,
        ros2_client::qos::Reliability::Reliable { .. }
    );
    (u64::from(reliable) << 32) | crate::qos::depth(qos) as u64
}

/// One subscription of a [`DdsFanout`]: its own DDS reader (so every node shows its
/// subscription in the ROS graph, as `ros2 node info` expects), its queue and its link faults.
struct Member<T: Message> {
    id: u64,
    rank: u64,
    reader: ros2_client::Subscription<T>,
    sink: Sink<T>,
    /// Link faults of this subscription (`crate::link_faults`), if a rule matches its topic.
    faults: Option<Arc<crate::link_faults::FaultLine<T>>>,
}

/// What a subscription brings to a [`DdsFanout`].
pub(crate) struct NewMember<T: Message> {
    pub(crate) reader: ros2_client::Subscription<T>,
    pub(crate) qos: QosProfile,
    pub(crate) sink: Sink<T>,
    pub(crate) faults: Option<Arc<crate::link_faults::FaultLine<T>>>,
}

struct FanoutState<T: Message> {
    members: Vec<Member<T>>,
    /// Index (in `members`) of the member whose reader the pump takes from; the other
    /// readers stay unread (rustdds keeps one topic cache per participant and topic, so an
    /// unread reader holds no samples of its own).
    active: Option<usize>,
    /// The pump's registry and this fan-out's token, once the pump added it.
    reg: Option<(mio1::Registry, mio1::Token)>,
    /// Per writer, the newest sequence number handed out: a reader taking over from another
    /// one skips what its predecessor delivered already.
    last_sn: Vec<(Gid, i64)>,
    /// The last member left: a new subscription of the topic starts a new fan-out.
    closed: bool,
    next_id: u64,
    /// Samples taken from DDS (other participants' writers), for [`Subscription::dds_samples_taken`].
    taken: u64,
}

/// The DDS side of one topic in a container: ONE reader taken by the pump, each sample
/// fanned out to every (volatile) subscription of the topic in the container, as the
/// [`LocalBus`] does for in-memory publishers (the 2nd..Nth copies by `clone_from` from the
/// topic's pool). Every subscription still creates its own DDS reader for the graph, but
/// only the strongest one's ([`qos_rank`]: reliable, then deepest) is read; each sink keeps
/// its own depth and link faults. A dropped subscription takes its reader away at once; if
/// it was the one being read, the next strongest takes over (skipping what was already
/// handed out, by writer sequence number). The fan-out ends with its last subscription.
/// Transient-local subscriptions get a fan-out of their own (their history is per reader).
pub(crate) struct DdsFanout<T: Message> {
    state: Mutex<FanoutState<T>>,
    topic: String,
    /// GUID prefix of this container's participant (first 12 bytes of a Gid).
    own_prefix: [u8; 12],
    pool: Arc<Pool<T>>,
}

impl<T: Message> DdsFanout<T> {
    /// A fan-out with its first subscription (member id 0); the pump registers it.
    fn new(
        topic: &str,
        own_prefix: [u8; 12],
        pool: Arc<Pool<T>>,
        first: NewMember<T>,
    ) -> Arc<Self> {
        let f = Arc::new(DdsFanout {
            state: Mutex::new(FanoutState {
                members: Vec::with_capacity(4),
                active: None,
                reg: None,
                last_sn: Vec::with_capacity(4),
                closed: false,
                next_id: 0,
                taken: 0,
            }),
            topic: topic.to_string(),
            own_prefix,
            pool,
        });
        let mut st = f.state.lock().unwrap();
        f.push(&mut st, first);
        drop(st);
        f
    }

    fn push(&self, st: &mut FanoutState<T>, m: NewMember<T>) -> u64 {
        let id = st.next_id;
        st.next_id += 1;
        st.members.push(Member {
            id,
            rank: qos_rank(&m.qos),
            reader: m.reader,
            sink: m.sink,
            faults: m.faults,
        });
        self.choose_active(st);
        id
    }

    /// Adds a subscription. `Err` gives it back when this fan-out has ended (its last
    /// subscription left): the caller starts a new one.
    fn join(&self, m: Box<NewMember<T>>) -> Result<u64, Box<NewMember<T>>> {
        let mut st = self.state.lock().unwrap();
        if st.closed {
            return Err(m);
        }
        Ok(self.push(&mut st, *m))
    }

    /// Removes a subscription (its reader goes with it). False if it was not a member.
    pub(crate) fn leave(&self, id: u64) -> bool {
        let mut st = self.state.lock().unwrap();
        let Some(i) = st.members.iter().position(|m| m.id == id) else {
            return false;
        };
        if st.active == Some(i) {
            Self::deregister(&mut st);
        }
        let gone = st.members.remove(i);
        if let Some(a) = st.active {
            if a > i {
                st.active = Some(a - 1);
            }
        }
        if st.members.is_empty() {
            st.closed = true;
        } else {
            self.choose_active(&mut st);
        }
        drop(st);
        drop(gone); // the DDS reader, outside the lock
        true
    }

    /// Samples this fan-out took from DDS so far.
    pub(crate) fn taken(&self) -> u64 {
        self.state.lock().unwrap().taken
    }

    fn deregister(st: &mut FanoutState<T>) {
        if let (Some(a), Some((reg, _))) = (st.active, &st.reg) {
            if let Err(e) = reg.deregister(&mut st.members[a].reader) {
                eprintln!("coop_runtime: DDS reader deregistration failed: {e}");
            }
        }
        st.active = None;
    }

    /// Makes the strongest member (the first of equals: the earliest) the one read, and
    /// (re)registers its reader with the pump when it changed.
    fn choose_active(&self, st: &mut FanoutState<T>) {
        let mut best: Option<usize> = None;
        for (i, m) in st.members.iter().enumerate() {
            if best.is_none_or(|b| m.rank > st.members[b].rank) {
                best = Some(i);
            }
        }
        if best == st.active {
            return;
        }
        Self::deregister(st);
        st.active = best;
        if let (Some(b), Some((reg, tok))) = (best, &st.reg) {
            if let Err(e) = reg.register(&mut st.members[b].reader, *tok, Interest::READABLE) {
                eprintln!(
                    "coop_runtime: {}: DDS reader registration failed: {e}",
                    self.topic
                );
            }
            // The new reader may hold samples already: drain it now (what its predecessor
            // handed out is skipped by sequence number).
            self.drain(st);
        }
    }

    /// Takes everything the active reader has and hands it to every member. False once the
    /// fan-out has ended.
    fn drain(&self, st: &mut FanoutState<T>) -> bool {
        let Some(a) = st.active else {
            return !st.closed;
        };
        let mut errors = 0;
        crate::pump::count(&self.topic, 2);
        loop {
            let taken = st.members[a].reader.take();
            match taken {
                Ok(Some((msg, info))) => {
                    let gid = info.publisher_gid();
                    if prefix_of(gid) == self.own_prefix {
                        crate::pump::count(&self.topic, 1);
                        self.pool.give(msg);
                        continue; // came in memory
                    }
                    let sn = info.sequence_number();
                    match st.last_sn.iter_mut().find(|(g, _)| *g == gid) {
                        Some((_, last)) if sn <= *last => {
                            self.pool.give(msg);
                            continue; // handed out by the reader read before this one
                        }
                        Some((_, last)) => *last = sn,
                        None => st.last_sn.push((gid, sn)),
                    }
                    crate::pump::count(&self.topic, 0);
                    st.taken += 1;
                    self.fan_out(&st.members, msg);
                }
                Ok(None) => return true,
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

    /// Copies for the first members (`clone_from` into pooled messages), the message itself
    /// for the last; each through its link faults.
    fn fan_out(&self, members: &[Member<T>], msg: T) {
        let Some((last, rest)) = members.split_last() else {
            self.pool.give(msg);
            return;
        };
        for m in rest {
            if m.sink.is_alive() {
                Self::admit(m, self.pool.copy_of(&msg));
            }
        }
        Self::admit(last, msg);
    }

    fn admit(m: &Member<T>, msg: T) {
        match &m.faults {
            Some(f) => f.admit(msg),
            None => m.sink.push(msg),
        };
    }
}

/// The pump's side of a [`DdsFanout`].
pub(crate) struct FanoutItem<T: Message> {
    pub(crate) fanout: Arc<DdsFanout<T>>,
}

impl<T: Message> PumpItem for FanoutItem<T> {
    fn source(&mut self) -> &mut dyn Source {
        unreachable!("a fan-out registers its active reader itself (PumpItem::register)")
    }

    fn register(&mut self, registry: &mio1::Registry, token: mio1::Token) -> std::io::Result<()> {
        let mut st = self.fanout.state.lock().unwrap();
        // A member that joined before the pump added the fan-out was chosen unregistered.
        st.active = None;
        st.reg = Some((registry.try_clone()?, token));
        self.fanout.choose_active(&mut st);
        Ok(())
    }

    fn on_ready(&mut self) -> bool {
        let mut st = self.fanout.state.lock().unwrap();
        self.fanout.drain(&mut st)
    }
}

pub(crate) fn prefix_of(g: Gid) -> [u8; 12] {
    let mut p = [0u8; 12];
    p.copy_from_slice(&g.as_bytes()[..12]);
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_msgs::std_msgs::String as Text;

    fn text(s: &str) -> Text {
        Text { data: s.into() }
    }

    fn sub(owner: usize) -> (Subscription<Text>, Sink<Text>) {
        make_subscription::<Text>(
            "/t",
            &crate::qos::reliable_state(),
            None,
            owner,
            crate::executor::Notify::new(),
        )
    }

    #[test]
    fn a_batch_holds_messages_until_it_ends() {
        let (a, sa) = sub(1);
        let (b, sb) = sub(2);
        {
            let _batch = Batch::begin();
            assert!(sa.push(text("a1")));
            assert!(sb.push(text("b1")));
            {
                let _inner = Batch::begin();
                assert!(sa.push(text("a2"))); // second for the same sink: a1 goes at once
            }
            assert_eq!(a.try_recv().map(|m| m.data), Some("a1".into()));
            assert!(a.try_recv().is_none(), "a2 held until the outer batch ends");
            assert!(b.try_recv().is_none(), "b1 held until the outer batch ends");
        }
        assert_eq!(a.try_recv().map(|m| m.data), Some("a2".into()));
        assert_eq!(b.try_recv().map(|m| m.data), Some("b1".into()));
        // without a batch: at once
        assert!(sb.push(text("b2")));
        assert_eq!(b.try_recv().map(|m| m.data), Some("b2".into()));
    }

    #[test]
    fn a_batch_is_per_thread() {
        let (a, sa) = sub(1);
        let _batch = Batch::begin();
        std::thread::spawn(move || assert!(sa.push(text("x"))))
            .join()
            .unwrap();
        assert_eq!(a.try_recv().map(|m| m.data), Some("x".into()));
    }

    struct Recorder {
        owner: usize,
        name: &'static str,
        log: Arc<Mutex<Vec<&'static str>>>,
    }

    impl Flush for Recorder {
        fn owner(&self) -> usize {
            self.owner
        }
        fn flush(&self) {
            self.log.lock().unwrap().push(self.name);
        }
    }

    #[test]
    fn a_batch_flushes_grouped_by_node_in_order_of_first_appearance() {
        let log = Arc::new(Mutex::new(vec![]));
        {
            let _batch = Batch::begin();
            for (owner, name) in [(1, "1a"), (2, "2b"), (1, "1c"), (3, "3d"), (2, "2e")] {
                batch_defer(Arc::new(Recorder {
                    owner,
                    name,
                    log: Arc::clone(&log),
                }));
            }
        }
        assert_eq!(*log.lock().unwrap(), ["1a", "1c", "2b", "2e", "3d"]);
    }

    #[test]
    fn a_batch_hands_each_node_its_messages_together() {
        // Owner 1 gets two messages published around one of owner 2: at the end of the batch
        // owner 1's two arrive back to back, before owner 2's.
        let (a1, sa1) = sub(1);
        let (a2, sa2) = sub(1);
        let (b, sb) = sub(2);
        let ws = WaitSet::new();
        let bits = [
            a1.wake_in(&ws).unwrap(),
            a2.wake_in(&ws).unwrap(),
            b.wake_in(&ws).unwrap(),
        ];
        assert_eq!(bits, [1, 2, 4]);
        {
            let _batch = Batch::begin();
            sa1.push(text("a1"));
            sb.push(text("b"));
            sa2.push(text("a2"));
            assert_eq!(ws.ready(), 0, "nothing handed over inside the batch");
        }
        assert_eq!(ws.ready(), 7);
        assert!(a1.try_recv().is_some() && a2.try_recv().is_some() && b.try_recv().is_some());
    }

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

    #[test]
    fn owned_delivery_moves_the_message_into_the_last_subscription() {
        let bus = LocalBus::<Text>::new();
        let (a, sa) = sub(1);
        let (b, sb) = sub(2);
        bus.add_sink(sa, false);
        bus.add_sink(sb, false);
        assert_eq!(bus.deliver_owned(text("m")), 2);
        assert_eq!(a.try_recv().unwrap().data, "m");
        assert_eq!(b.try_recv().unwrap().data, "m");
        drop(a);
        assert_eq!(bus.deliver_owned(text("n")), 1);
        assert_eq!(
            bus.sinks.read().unwrap().len(),
            1,
            "the dead sink is pruned"
        );
        assert_eq!(b.try_recv().unwrap().data, "n");
        assert_eq!(LocalBus::<Text>::new().deliver_owned(text("x")), 0);
    }
}

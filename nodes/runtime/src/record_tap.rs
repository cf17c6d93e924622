//! The in-memory recording tap: a recorder that runs as a component inside a container (as
//! rosbag2's recorder does in a component container) takes every message its publishers publish,
//! with no DDS hop and no serialisation on the publishing thread.
//!
//! [`Container::record_tap`](crate::Container::record_tap) installs one [`RecordHub`] on a
//! container. From then on every publisher created in the container whose topic the hub selects
//! gets a [`TopicTap`]: each publish copies the message with its wall-clock time into the topic's
//! filling batch, a bounded buffer of at most `depth` messages. The recorder's own thread swaps
//! that batch for the one it emptied before ([`TapSource::drain`]), then serialises each message
//! of the full batch once (CDR, the bytes DDS would carry).
//!
//! Why batches and not a queue of single messages: the publisher and the recorder run on two
//! cores, and a queue hands every message (and the pooled copy it came in) across the cores one
//! by one, each a cache-line transfer on the control thread. Measured on the paper team (team
//! shape, lockstep, 2-core VM, `perf`): a crossbeam queue plus a message pool cost the control
//! thread about 1.2 us per recorded message, 0.96 s over 814 k messages, nearly doubling its CPU
//! time. A batch is swapped once per recorder pass, its slots keep their messages, so a copy is a
//! `clone_from` into a message whose buffers already have the capacity: a warm stream allocates
//! nothing, and the control thread takes one uncontended lock per publish.
//!
//! When the filling batch is full the publish either waits for the recorder's next swap
//! ([`WhenFull::Wait`]: lockstep, where no deadline exists and a bag must hold every message) or
//! drops the message and counts it ([`WhenFull::Drop`]: realtime, the control path never blocks).
//! Each topic counts what was published and what was dropped, so a bag says exactly what it lacks.
//!
//! Install the hub before the container's other nodes create their publishers: a message published
//! before its publisher had a tap is not counted and not recorded.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use crate::message::Message;
use crate::qos::QosProfile;

/// What a publish does when its topic's batch is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WhenFull {
    /// Wait until the recorder took the full batch (lockstep: lossless, the step waits).
    Wait,
    /// Drop the new message and count it (realtime: the control path never waits).
    Drop,
}

impl WhenFull {
    /// `wait` or `drop`.
    pub fn parse(s: &str) -> Option<WhenFull> {
        match s {
            "wait" => Some(WhenFull::Wait),
            "drop" => Some(WhenFull::Drop),
            _ => None,
        }
    }
}

/// How a container's recording tap works.
pub struct TapOptions {
    /// Which topics (absolute names) to record.
    pub selects: Box<dyn Fn(&str) -> bool + Send + Sync>,
    /// Messages each topic's batch holds between two takes of the recorder.
    pub depth: usize,
    /// What a publish does when the batch is full.
    pub when_full: WhenFull,
}

/// Counts of one tapped topic.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TapCounts {
    /// Messages published on the topic in this container since its tap was attached.
    pub published: u64,
    /// Of those, messages dropped because the batch was full ([`WhenFull::Drop`]).
    pub dropped: u64,
    /// Publishes that found the batch full and waited ([`WhenFull::Wait`]).
    pub waited: u64,
}

/// One tapped topic as the recorder's thread sees it (the message type erased).
pub trait TapSource: Send + Sync {
    /// The resolved topic name.
    fn topic(&self) -> &str;
    /// `pkg/msg/Type`.
    fn type_name(&self) -> &'static str;
    /// The QoS of each publisher of the topic in this container, in creation order.
    fn offered_qos(&self) -> Vec<QosProfile>;
    /// Takes every message published since the last call: serialises it into `buf` (CDR with its encapsulation header,
    /// the bytes a DDS reader would receive) and calls `out(publish time [ns since the epoch],
    /// bytes)`. Stops early when `out` returns false. Returns how many messages it took.
    fn drain(&self, buf: &mut Vec<u8>, out: &mut dyn FnMut(u64, &[u8]) -> bool) -> usize;
    /// The topic's counts now.
    fn counts(&self) -> TapCounts;
    /// The recorder stopped taking (finished or failed): from now on a publish drops its message
    /// and counts it instead of waiting for a swap that never comes.
    fn close(&self);
    /// Messages a serialisation failed on (then not recorded; none for well-formed messages).
    fn failed(&self) -> u64;
}

/// Messages of one topic in publish order: `items[..len]` are taken; the slots after `len` keep
/// older messages whose buffers the next copies reuse.
struct Batch<T> {
    items: Vec<(u64, T)>,
    len: usize,
}

impl<T> Batch<T> {
    fn new() -> Self {
        Batch {
            items: vec![],
            len: 0,
        }
    }
}

/// The two batches of one topic between its publishers and the recorder.
pub(crate) struct TopicTap<T> {
    topic: String,
    depth: usize,
    when_full: WhenFull,
    /// The batch publishes copy into.
    filling: Mutex<Batch<T>>,
    /// Signalled when the recorder swapped `filling` (a waiting publish retries).
    swapped: Condvar,
    /// The batch the recorder's thread serialises (only it locks this one).
    taken: Mutex<Batch<T>>,
    /// Set by [`TapSource::close`].
    closed: AtomicBool,
    qos: Mutex<Vec<QosProfile>>,
    published: AtomicU64,
    dropped: AtomicU64,
    waited: AtomicU64,
    failed: AtomicU64,
}

fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

fn lock<X>(m: &Mutex<X>) -> MutexGuard<'_, X> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Tries the lock [`SPIN_TRIES`] times, spinning between tries: `None` if it stayed taken.
fn spin_lock<X>(m: &Mutex<X>) -> Option<MutexGuard<'_, X>> {
    for _ in 0..SPIN_TRIES {
        match m.try_lock() {
            Ok(g) => return Some(g),
            Err(std::sync::TryLockError::Poisoned(e)) => return Some(e.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => std::hint::spin_loop(),
        }
    }
    None
}

/// How often a realtime publish tries a batch the recorder is swapping (about a microsecond in
/// all, against the nanoseconds a swap holds it).
const SPIN_TRIES: usize = 256;

impl<T: Message> TopicTap<T> {
    /// Called by every publish on the topic: copies `msg` into the filling batch.
    pub(crate) fn push(&self, msg: &T) {
        self.published.fetch_add(1, Ordering::Relaxed);
        let t = now_ns();
        let mut b = match self.when_full {
            WhenFull::Wait => lock(&self.filling),
            // realtime: never block behind the recorder's swap (its thread may be preempted
            // while it holds the lock); a swap takes nanoseconds, so a short spin finds the
            // lock free, and if it does not the message is dropped and counted
            WhenFull::Drop => match spin_lock(&self.filling) {
                Some(b) => b,
                None => {
                    self.dropped.fetch_add(1, Ordering::Relaxed);
                    return;
                }
            },
        };
        let mut waited = false;
        loop {
            let closed = self.closed.load(Ordering::Acquire);
            if b.len < self.depth && !closed {
                break;
            }
            if closed || self.when_full == WhenFull::Drop {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                return;
            }
            if !waited {
                waited = true;
                self.waited.fetch_add(1, Ordering::Relaxed);
            }
            b = self.swapped.wait(b).unwrap_or_else(|e| e.into_inner());
        }
        let i = b.len;
        match b.items.get_mut(i) {
            Some(slot) => {
                slot.0 = t;
                slot.1.clone_from(msg);
            }
            None => b.items.push((t, msg.clone())),
        }
        b.len = i + 1;
    }
}

impl<T: Message> TapSource for TopicTap<T> {
    fn topic(&self) -> &str {
        &self.topic
    }
    fn type_name(&self) -> &'static str {
        T::type_name()
    }
    fn offered_qos(&self) -> Vec<QosProfile> {
        lock(&self.qos).clone()
    }
    fn drain(&self, buf: &mut Vec<u8>, out: &mut dyn FnMut(u64, &[u8]) -> bool) -> usize {
        let mut taken = lock(&self.taken);
        {
            let mut filling = lock(&self.filling);
            if filling.len == 0 {
                return 0;
            }
            // `taken` was emptied by the last drain (len 0): it becomes the filling batch
            std::mem::swap(&mut *filling, &mut *taken);
        }
        self.swapped.notify_all();
        let n = taken.len;
        for (t, m) in &taken.items[..n] {
            if coop_msgs::cdr::to_cdr_into(m, buf).is_err() {
                self.failed.fetch_add(1, Ordering::Relaxed);
                continue;
            }
            if !out(*t, buf) {
                break;
            }
        }
        taken.len = 0;
        n
    }
    fn counts(&self) -> TapCounts {
        TapCounts {
            published: self.published.load(Ordering::Relaxed),
            dropped: self.dropped.load(Ordering::Relaxed),
            waited: self.waited.load(Ordering::Relaxed),
        }
    }
    fn failed(&self) -> u64 {
        self.failed.load(Ordering::Relaxed)
    }
    fn close(&self) {
        // under the batch's lock, so a publish either sees it or is already waiting
        let _b = lock(&self.filling);
        self.closed.store(true, Ordering::Release);
        self.swapped.notify_all();
    }
}

/// A container's recording tap: the set of tapped topics, in the order their first publisher
/// appeared. Shared by the container (which adds topics) and the recorder (which drains them).
pub struct RecordHub {
    opts: TapOptions,
    sources: Mutex<Vec<Arc<dyn TapSource>>>,
}

impl RecordHub {
    pub(crate) fn new(opts: TapOptions) -> Arc<RecordHub> {
        Arc::new(RecordHub {
            opts,
            sources: Mutex::new(vec![]),
        })
    }

    /// Does the hub record `topic`?
    pub fn selects(&self, topic: &str) -> bool {
        (self.opts.selects)(topic)
    }

    /// The tapped topics from index `from` on (the recorder asks for the new ones).
    pub fn sources_from(&self, from: usize) -> Vec<Arc<dyn TapSource>> {
        let s = self.sources.lock().unwrap();
        s.get(from..).map(|v| v.to_vec()).unwrap_or_default()
    }

    /// Every tapped topic.
    pub fn sources(&self) -> Vec<Arc<dyn TapSource>> {
        self.sources_from(0)
    }

    /// The tap of a new publisher on `topic` (`existing`: the topic's tap if it has one),
    /// creating and registering it for the first publisher.
    pub(crate) fn tap_for<T: Message>(
        &self,
        topic: &str,
        qos: &QosProfile,
        existing: Option<&Arc<TopicTap<T>>>,
    ) -> Arc<TopicTap<T>> {
        if let Some(t) = existing {
            lock(&t.qos).push(qos.clone());
            return Arc::clone(t);
        }
        let tap = Arc::new(TopicTap {
            topic: topic.to_string(),
            depth: self.opts.depth.max(1),
            when_full: self.opts.when_full,
            filling: Mutex::new(Batch::new()),
            swapped: Condvar::new(),
            taken: Mutex::new(Batch::new()),
            closed: AtomicBool::new(false),
            qos: Mutex::new(vec![qos.clone()]),
            published: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
            waited: AtomicU64::new(0),
            failed: AtomicU64::new(0),
        });
        lock(&self.sources).push(Arc::clone(&tap) as Arc<dyn TapSource>);
        tap
    }
}

/// How long the recorder's thread sleeps when every queue was empty.
pub const IDLE_POLL: Duration = Duration::from_millis(1);

#[cfg(test)]
mod tests {
    use super::*;
    use coop_msgs::std_msgs::String as StringMsg;

    fn hub(depth: usize, when_full: WhenFull) -> Arc<RecordHub> {
        RecordHub::new(TapOptions {
            selects: Box::new(|t| t != "/skip"),
            depth,
            when_full,
        })
    }

    fn msg(s: &str) -> StringMsg {
        StringMsg { data: s.into() }
    }

    #[test]
    fn a_tap_queues_copies_and_the_drain_serialises_them_as_cdr() {
        let h = hub(8, WhenFull::Drop);
        assert!(h.selects("/a") && !h.selects("/skip"));
        let tap: Arc<TopicTap<StringMsg>> = h.tap_for("/a", &crate::qos::reliable_state(), None);
        tap.push(&msg("one"));
        tap.push(&msg("two"));
        let src = h.sources();
        assert_eq!(src.len(), 1);
        assert_eq!(src[0].topic(), "/a");
        assert_eq!(src[0].type_name(), "std_msgs/msg/String");
        let mut got = vec![];
        let mut buf = vec![];
        let n = src[0].drain(&mut buf, &mut |t, b| {
            got.push((t, b.to_vec()));
            true
        });
        assert_eq!(n, 2);
        assert_eq!(got[0].1, coop_msgs::cdr::to_cdr(&msg("one")).unwrap());
        assert_eq!(got[1].1, coop_msgs::cdr::to_cdr(&msg("two")).unwrap());
        assert!(got[0].0 <= got[1].0 && got[0].0 > 0);
        // the next batch reuses the slots: nothing more in them, nothing drained twice
        assert_eq!(src[0].drain(&mut buf, &mut |_, _| true), 0);
        tap.push(&msg("three"));
        let mut again = vec![];
        src[0].drain(&mut buf, &mut |_, b| {
            again.push(coop_msgs::cdr::from_cdr::<StringMsg>(b).unwrap().data);
            true
        });
        assert_eq!(again, ["three"]);
        assert_eq!(
            src[0].counts(),
            TapCounts {
                published: 3,
                dropped: 0,
                waited: 0
            }
        );
    }

    #[test]
    fn a_full_queue_drops_and_counts_in_drop_mode() {
        let h = hub(2, WhenFull::Drop);
        let tap: Arc<TopicTap<StringMsg>> = h.tap_for("/a", &crate::qos::sensor_data(), None);
        for i in 0..5 {
            tap.push(&msg(&i.to_string()));
        }
        let c = h.sources()[0].counts();
        assert_eq!((c.published, c.dropped), (5, 3));
        let mut n = 0;
        h.sources()[0].drain(&mut vec![], &mut |_, _| {
            n += 1;
            true
        });
        assert_eq!(n, 2, "published - dropped are in the batch");
    }

    #[test]
    fn a_full_queue_waits_for_the_recorder_in_wait_mode() {
        let h = hub(2, WhenFull::Wait);
        let tap: Arc<TopicTap<StringMsg>> = h.tap_for("/a", &crate::qos::sensor_data(), None);
        let h2 = Arc::clone(&h);
        let reader = std::thread::spawn(move || {
            let mut seen = vec![];
            let mut buf = vec![];
            while seen.len() < 100 {
                for s in h2.sources() {
                    s.drain(&mut buf, &mut |_, b| {
                        seen.push(coop_msgs::cdr::from_cdr::<StringMsg>(b).unwrap().data);
                        true
                    });
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            seen
        });
        for i in 0..100 {
            tap.push(&msg(&i.to_string()));
        }
        let seen = reader.join().unwrap();
        let want: Vec<String> = (0..100).map(|i| i.to_string()).collect();
        assert_eq!(seen, want, "every message, in order");
        let c = h.sources()[0].counts();
        assert_eq!((c.published, c.dropped), (100, 0));
        assert!(c.waited > 0, "the queue of 2 was full at times");
    }

    #[test]
    fn a_closed_tap_drops_instead_of_waiting() {
        let h = hub(1, WhenFull::Wait);
        let tap: Arc<TopicTap<StringMsg>> = h.tap_for("/a", &crate::qos::sensor_data(), None);
        tap.push(&msg("kept"));
        let t2 = Arc::clone(&tap);
        let blocked = std::thread::spawn(move || t2.push(&msg("waits, then dropped")));
        while h.sources()[0].counts().waited == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        h.sources()[0].close();
        blocked.join().unwrap();
        tap.push(&msg("dropped"));
        let c = h.sources()[0].counts();
        assert_eq!((c.published, c.dropped, c.waited), (3, 2, 1));
    }

    #[test]
    fn a_second_publisher_shares_the_topics_tap_and_adds_its_qos() {
        let h = hub(4, WhenFull::Drop);
        let a: Arc<TopicTap<StringMsg>> = h.tap_for("/a", &crate::qos::sensor_data(), None);
        let b = h.tap_for("/a", &crate::qos::reliable_state(), Some(&a));
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(h.sources().len(), 1);
        assert_eq!(h.sources()[0].offered_qos().len(), 2);
        assert_eq!(h.sources_from(1).len(), 0);
    }
}

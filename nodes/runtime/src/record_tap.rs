//! The in-memory recording tap: a recorder that runs as a component inside a container (as
//! rosbag2's recorder does in a component container) takes every message its publishers publish,
//! with no DDS hop and no serialisation on the publishing thread.
//!
//! [`Container::record_tap`](crate::Container::record_tap) installs one [`RecordHub`] on a
//! container. From then on every publisher created in the container whose topic the hub selects
//! gets a [`TopicTap`]: each publish puts a copy of the message (made in a pooled message by
//! `clone_from`, [`crate::loan`], so a warm stream allocates nothing) with its wall-clock time into
//! the topic's bounded queue. The recorder's own thread takes the queued messages
//! ([`TapSource::drain`]), serialises each one once (CDR, the bytes DDS would carry) and hands the
//! message back to the topic's pool.
//!
//! When a queue is full the publish either waits for the recorder ([`WhenFull::Wait`]: lockstep,
//! where no deadline exists and a bag must hold every message) or drops the message and counts it
//! ([`WhenFull::Drop`]: realtime, the control path never blocks). Each topic counts what was
//! published and what was dropped, so a bag says exactly what it lacks.
//!
//! Install the hub before the container's other nodes create their publishers: a message published
//! before its publisher had a tap is not counted and not recorded.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use crossbeam_channel::{Receiver, Sender, TrySendError};

use crate::loan::Pool;
use crate::message::Message;
use crate::qos::QosProfile;

/// What a publish does when its topic's queue is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WhenFull {
    /// Wait until the recorder took a message (lockstep: lossless, the step waits).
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
    /// Messages each topic's queue holds between two takes of the recorder.
    pub depth: usize,
    /// What a publish does when the queue is full.
    pub when_full: WhenFull,
}

/// Counts of one tapped topic.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TapCounts {
    /// Messages published on the topic in this container since its tap was attached.
    pub published: u64,
    /// Of those, messages dropped because the queue was full ([`WhenFull::Drop`]).
    pub dropped: u64,
    /// Publishes that found the queue full and waited ([`WhenFull::Wait`]).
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
    /// Takes every queued message: serialises it into `buf` (CDR with its encapsulation header,
    /// the bytes a DDS reader would receive) and calls `out(publish time [ns since the epoch],
    /// bytes)`. Stops early when `out` returns false. Returns how many messages it took.
    fn drain(&self, buf: &mut Vec<u8>, out: &mut dyn FnMut(u64, &[u8]) -> bool) -> usize;
    /// The topic's counts now.
    fn counts(&self) -> TapCounts;
    /// Messages a serialisation failed on (then not recorded; none for well-formed messages).
    fn failed(&self) -> u64;
}

/// The queue of one topic between its publishers and the recorder.
pub(crate) struct TopicTap<T> {
    topic: String,
    tx: Sender<(u64, T)>,
    rx: Receiver<(u64, T)>,
    pool: Arc<Pool<T>>,
    when_full: WhenFull,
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

impl<T: Message> TopicTap<T> {
    /// Called by every publish on the topic: queues a copy of `msg`.
    pub(crate) fn push(&self, msg: &T) {
        self.published.fetch_add(1, Ordering::Relaxed);
        let item = (now_ns(), self.pool.copy_of(msg));
        match self.tx.try_send(item) {
            Ok(()) => {}
            Err(TrySendError::Full(item)) => match self.when_full {
                WhenFull::Drop => {
                    self.dropped.fetch_add(1, Ordering::Relaxed);
                    self.pool.give(item.1);
                }
                WhenFull::Wait => {
                    self.waited.fetch_add(1, Ordering::Relaxed);
                    // the recorder's receiver lives as long as the hub (which holds this tap)
                    if let Err(e) = self.tx.send(item) {
                        self.dropped.fetch_add(1, Ordering::Relaxed);
                        self.pool.give(e.into_inner().1);
                    }
                }
            },
            Err(TrySendError::Disconnected(item)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                self.pool.give(item.1);
            }
        }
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
        self.qos.lock().unwrap().clone()
    }
    fn drain(&self, buf: &mut Vec<u8>, out: &mut dyn FnMut(u64, &[u8]) -> bool) -> usize {
        let mut n = 0;
        while let Ok((t, m)) = self.rx.try_recv() {
            n += 1;
            let ok = coop_msgs::cdr::to_cdr_into(&m, buf).is_ok();
            self.pool.give(m);
            if !ok {
                self.failed.fetch_add(1, Ordering::Relaxed);
                continue;
            }
            if !out(t, buf) {
                break;
            }
        }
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
    /// creating and registering it for the first publisher. The topic's pool grows by the queue
    /// depth, so queued copies circulate instead of being allocated.
    pub(crate) fn tap_for<T: Message>(
        &self,
        topic: &str,
        qos: &QosProfile,
        pool: Arc<Pool<T>>,
        existing: Option<&Arc<TopicTap<T>>>,
    ) -> Arc<TopicTap<T>> {
        if let Some(t) = existing {
            t.qos.lock().unwrap().push(qos.clone());
            return Arc::clone(t);
        }
        let depth = self.opts.depth.max(1);
        pool.reserve(pool.capacity() + depth);
        let (tx, rx) = crossbeam_channel::bounded(depth);
        let tap = Arc::new(TopicTap {
            topic: topic.to_string(),
            tx,
            rx,
            pool,
            when_full: self.opts.when_full,
            qos: Mutex::new(vec![qos.clone()]),
            published: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
            waited: AtomicU64::new(0),
            failed: AtomicU64::new(0),
        });
        self.sources
            .lock()
            .unwrap()
            .push(Arc::clone(&tap) as Arc<dyn TapSource>);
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
        let pool = Arc::new(Pool::<StringMsg>::new());
        let tap = h.tap_for("/a", &crate::qos::reliable_state(), Arc::clone(&pool), None);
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
        // the copies went back to the pool for the next publishes
        assert_eq!(pool.len(), 2);
        assert_eq!(
            src[0].counts(),
            TapCounts {
                published: 2,
                dropped: 0,
                waited: 0
            }
        );
    }

    #[test]
    fn a_full_queue_drops_and_counts_in_drop_mode() {
        let h = hub(2, WhenFull::Drop);
        let tap = h.tap_for(
            "/a",
            &crate::qos::sensor_data(),
            Arc::new(Pool::new()),
            None,
        );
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
        assert_eq!(n, 2, "published - dropped are in the queue");
    }

    #[test]
    fn a_full_queue_waits_for_the_recorder_in_wait_mode() {
        let h = hub(2, WhenFull::Wait);
        let tap = h.tap_for(
            "/a",
            &crate::qos::sensor_data(),
            Arc::new(Pool::new()),
            None,
        );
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
    fn a_second_publisher_shares_the_topics_tap_and_adds_its_qos() {
        let h = hub(4, WhenFull::Drop);
        let pool = Arc::new(Pool::<StringMsg>::new());
        let a = h.tap_for("/a", &crate::qos::sensor_data(), Arc::clone(&pool), None);
        let b = h.tap_for("/a", &crate::qos::reliable_state(), pool, Some(&a));
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(h.sources().len(), 1);
        assert_eq!(h.sources()[0].offered_qos().len(), 2);
        assert_eq!(h.sources_from(1).len(), 0);
    }
}

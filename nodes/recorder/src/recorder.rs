//! The recorder: discovers topics, subscribes with raw readers, hands every sample to a
//! writer thread that owns the bag.
//!
//! Threads:
//! - the caller's thread ([`Recorder::run`]): one mio poll over every raw reader; takes
//!   samples as they arrive and sends them down an unbounded channel (never touches the disk,
//!   so a slow disk never backs up into the DDS readers); every `discovery_period` it scans
//!   the DDS discovery data for new writers and subscribes to newly selected topics;
//! - the writer thread: receives topics and messages, writes them with [`BagWriter`], flushes
//!   a chunk at least every `flush_interval` even when nothing arrives, and finishes the bag
//!   (summary, index, `metadata.yaml`) when the channel closes. A write error stops the
//!   recording at once: the error (naming the file) is returned, never swallowed.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use coop_msgs::bag::{qos_profiles_to_yaml, BagError, BagMetadata, BagWriter, QosProfile};
use coop_runtime::Shutdown;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender};
use ros2_client::dds::rustdds::mio1::{Events, Interest, Poll, Token};
use ros2_client::dds::rustdds::no_key::SimpleDataReader;
use ros2_client::dds::rustdds::{
    DomainParticipant, QosPolicyBuilder, RTPSEntity, Subscriber, Timestamp, TopicKind, GUID,
};

use crate::config::RecorderConfig;
use crate::definitions::Definitions;
use crate::discovery::{dds_topic_name, offered_profile, ros_topic_name, ros_type_name, ReaderQos};
use crate::errors::RecorderError;
use crate::raw::{RawAdapter, RawSample};
use crate::status::StatusPublisher;
pub use crate::summary::{loss_entries, PublishedBy, RecordSummary, SkippedTopic, TopicSummary};
use coop_graph::recorder_status::Held;

/// A line of the recorder's log (level, text). The node binary prints them on stderr.
pub type LogFn = Arc<dyn Fn(&str, &str) + Send + Sync>;

enum Cmd {
    Topic {
        name: String,
        type_name: String,
        definition: String,
        type_hash: String,
        qos_yaml: String,
    },
    Msg {
        idx: usize,
        log_ns: u64,
        publish_ns: u64,
        data: Vec<u8>,
    },
    /// A `custom_data` entry of `metadata.yaml`.
    Custom { key: String, value: String },
}

struct ReaderSlot {
    topic: String,
    type_name: String,
    reader: SimpleDataReader<RawSample, RawAdapter>,
    qos: ReaderQos,
    received: u64,
    bytes: u64,
    errors: u64,
    /// writers already checked against this reader's QoS
    writers: HashSet<GUID>,
    /// last DDS sequence number taken per writer, and samples missing between them
    last_sn: HashMap<GUID, i64>,
    missed: u64,
    /// samples each writer wrote before the first one the recorder took (sequence numbers
    /// start at 1)
    missed_before_first: u64,
}

impl ReaderSlot {
    /// What the bag holds of this topic so far.
    fn held(&self) -> Held {
        match (self.received, self.missed + self.missed_before_first) {
            (0, _) => Held::NoMessageYet,
            (_, 0) => Held::FromFirst,
            (_, n) => Held::Missing(n),
        }
    }
}

/// What discovery shows of one topic: DDS type names, (writer, offered QoS) pairs.
type SeenTopic = (Vec<String>, Vec<(GUID, QosProfile)>);

/// Nanoseconds since the Unix epoch of an RTPS timestamp.
pub fn timestamp_nanos(t: Timestamp) -> u64 {
    let ticks = t.to_ticks();
    let secs = ticks >> 32;
    let frac = ticks & 0xffff_ffff;
    secs * 1_000_000_000 + ((frac * 1_000_000_000) >> 32)
}

/// A recorder on a DDS participant.
pub struct Recorder {
    config: RecorderConfig,
    dp: DomainParticipant,
    own_prefix: [u8; 12],
    subscriber: Subscriber,
    definitions: Definitions,
    tx: Option<Sender<Cmd>>,
    writer: Option<JoinHandle<Result<BagMetadata, BagError>>>,
    failed: Arc<AtomicBool>,
    readers: Vec<ReaderSlot>,
    skipped: BTreeMap<String, SkippedTopic>,
    warned: HashSet<String>,
    log: LogFn,
    max_backlog: usize,
    status: Option<StatusPublisher>,
}

fn writer_loop(
    mut bag: BagWriter,
    rx: Receiver<Cmd>,
    tick: Duration,
    failed: Arc<AtomicBool>,
    shutdown: Shutdown,
) -> Result<BagMetadata, BagError> {
    let mut ids = Vec::new();
    let mut step = || -> Result<bool, BagError> {
        match rx.recv_timeout(tick) {
            Ok(Cmd::Topic {
                name,
                type_name,
                definition,
                type_hash,
                qos_yaml,
            }) => {
                ids.push(bag.add_topic_with_hash(
                    &name,
                    &type_name,
                    &definition,
                    &qos_yaml,
                    &type_hash,
                )?);
            }
            Ok(Cmd::Msg {
                idx,
                log_ns,
                publish_ns,
                data,
            }) => bag.write_id(ids[idx], log_ns, publish_ns, &data)?,
            Ok(Cmd::Custom { key, value }) => bag.set_custom_data(&key, &value),
            Err(RecvTimeoutError::Timeout) => {
                bag.flush_if_due()?;
            }
            Err(RecvTimeoutError::Disconnected) => return Ok(false),
        }
        Ok(true)
    };
    loop {
        match step() {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                failed.store(true, Ordering::Release);
                shutdown.trigger();
                // the bag's Drop tries to close the file; the error is what counts
                return Err(e);
            }
        }
    }
    bag.finish()
}

/// The message definitions (coop_msgs, `msg_paths`, AMENT_PREFIX_PATH) and the new bag of a
/// recording: an unwritable or non-empty output is an error naming the path.
pub(crate) fn open_bag(config: &RecorderConfig) -> Result<(Definitions, BagWriter), RecorderError> {
    let definitions = Definitions::load_with_ament(&config.msg_paths)?;
    let bag = BagWriter::create_with(&config.output, config.bag.clone()).map_err(|e| {
        RecorderError::Bag {
            dir: config.output.clone(),
            source: e,
        }
    })?;
    Ok((definitions, bag))
}

impl Recorder {
    /// Creates the bag (an unwritable or non-empty output is an error here, naming the
    /// path) and starts the writer thread. `shutdown` is triggered if writing fails.
    pub fn new(
        config: RecorderConfig,
        dp: DomainParticipant,
        shutdown: Shutdown,
        log: LogFn,
    ) -> Result<Recorder, RecorderError> {
        let (definitions, bag) = open_bag(&config)?;
        let subscriber = dp
            .create_subscriber(&QosPolicyBuilder::new().build())
            .map_err(RecorderError::dds)?;
        let mut own_prefix = [0u8; 12];
        own_prefix.copy_from_slice(&dp.guid().to_bytes()[..12]);
        let (tx, rx) = crossbeam_channel::unbounded();
        let failed = Arc::new(AtomicBool::new(false));
        let f2 = Arc::clone(&failed);
        let tick = (config.bag.flush_interval / 4).max(Duration::from_millis(5));
        let writer = std::thread::Builder::new()
            .name("coop_bag_writer".into())
            .spawn(move || writer_loop(bag, rx, tick, f2, shutdown))
            .map_err(|e| RecorderError::Dds(format!("cannot start the writer thread: {e}")))?;
        Ok(Recorder {
            config,
            dp,
            own_prefix,
            subscriber,
            definitions,
            tx: Some(tx),
            writer: Some(writer),
            failed,
            readers: vec![],
            skipped: BTreeMap::new(),
            warned: HashSet::new(),
            log,
            max_backlog: 0,
            status: None,
        })
    }

    /// Publishes what the recorder holds of each topic on `status` when it changes
    /// ([`crate::status`]).
    pub fn with_status(mut self, status: StatusPublisher) -> Recorder {
        self.status = Some(status);
        self
    }

    fn publish_status(&mut self) {
        if let Some(s) = self.status.as_mut() {
            s.publish_if_due(self.readers.iter().map(|r| (r.topic.as_str(), r.held())));
        }
    }

    fn info(&self, msg: &str) {
        (self.log)("INFO", msg)
    }
    fn warn(&self, msg: &str) {
        (self.log)("WARN", msg)
    }

    /// Records until `shutdown` is triggered (signal, or a failed write), then finishes the
    /// bag and returns what was recorded.
    pub fn run(mut self, shutdown: &Shutdown) -> Result<RecordSummary, RecorderError> {
        let t0 = Instant::now();
        let mut poll = Poll::new().map_err(RecorderError::dds)?;
        let mut events = Events::with_capacity(256);
        let period = self.config.discovery_period;
        let mut last_scan: Option<Instant> = None;
        self.info(&format!(
            "recording into {} ({})",
            self.config.output.display(),
            describe_selection(&self.config)
        ));
        while !shutdown.is_triggered() {
            if last_scan.is_none_or(|t| t.elapsed() >= period) {
                self.scan(&poll)?;
                last_scan = Some(Instant::now());
                // safety net against a missed edge: take whatever is queued
                for i in 0..self.readers.len() {
                    self.drain(i);
                }
            }
            let wait = period
                .saturating_sub(last_scan.map(|t| t.elapsed()).unwrap_or_default())
                .max(Duration::from_millis(1));
            if let Err(e) = poll.poll(&mut events, Some(wait)) {
                if e.kind() != std::io::ErrorKind::Interrupted {
                    return Err(RecorderError::Dds(format!("poll: {e}")));
                }
            }
            for ev in events.iter() {
                let i = ev.token().0;
                if i < self.readers.len() {
                    self.drain(i);
                }
            }
            self.publish_status();
        }
        // last samples already in the readers' caches
        for i in 0..self.readers.len() {
            self.drain(i);
        }
        self.finish(t0)
    }

    /// Each reader's published count, who counted it, and how many of them were never on DDS: the
    /// team's reports (`publisher_counts`) for a topic whose every writer heard is one of theirs, else
    /// the writers' sequence numbers.
    fn published_counts(&self) -> Vec<(u64, PublishedBy, u64)> {
        let reports = self.config.publisher_counts.as_deref().and_then(|dir| {
            match coop_runtime::published::read_reports(dir) {
                Ok(r) if r.files == 0 => {
                    self.warn(&format!(
                        "no publish counts in {}: published counted from sequence numbers",
                        dir.display()
                    ));
                    None
                }
                Ok(r) => Some(r),
                Err(e) => {
                    self.warn(&format!(
                        "publish counts unreadable ({e}): published counted from sequence numbers"
                    ));
                    None
                }
            }
        });
        self.readers
            .iter()
            .map(|r| {
                let by_sn: u64 = r.last_sn.values().map(|&sn| sn.max(0) as u64).sum();
                match reports.as_ref().and_then(|p| p.topics.get(&r.topic)) {
                    Some(c) if r.last_sn.len() <= c.writers as usize && c.on_dds >= by_sn => (
                        c.published,
                        PublishedBy::Publishers,
                        c.published.saturating_sub(c.on_dds),
                    ),
                    Some(c) => {
                        self.warn(&format!(
                            "{}: {} writers heard, {} counted ({} messages on DDS, sequence numbers say {by_sn}): published counted from sequence numbers",
                            r.topic,
                            r.last_sn.len(),
                            c.writers,
                            c.on_dds
                        ));
                        (by_sn, PublishedBy::SequenceNumbers, 0)
                    }
                    None => (by_sn, PublishedBy::SequenceNumbers, 0),
                }
            })
            .collect()
    }

    fn finish(mut self, t0: Instant) -> Result<RecordSummary, RecorderError> {
        let published = self.published_counts();
        if let Some(tx) = &self.tx {
            for (r, &(n, _, never_sent)) in self.readers.iter().zip(&published) {
                let in_bag = r.received; // the samples sent to the bag
                let missing = n.saturating_sub(never_sent).saturating_sub(in_bag);
                for (key, value) in loss_entries(&r.topic, n, missing) {
                    let _ = tx.send(Cmd::Custom { key, value });
                }
            }
        }
        drop(self.tx.take());
        let result = self
            .writer
            .take()
            .expect("writer thread")
            .join()
            .map_err(|_| RecorderError::Dds("the writer thread panicked".into()))?;
        let metadata = result.map_err(|e| RecorderError::Bag {
            dir: self.config.output.clone(),
            source: e,
        })?;
        let counts: HashMap<&str, u64> = metadata
            .topics
            .iter()
            .map(|t| (t.name.as_str(), t.message_count))
            .collect();
        let topics = self
            .readers
            .iter()
            .zip(&published)
            .map(|(r, &(published, published_by, never_sent))| TopicSummary {
                topic: r.topic.clone(),
                type_name: r.type_name.clone(),
                received: r.received,
                written: counts.get(r.topic.as_str()).copied().unwrap_or(0),
                bytes: r.bytes,
                errors: r.errors,
                missed: r.missed + r.missed_before_first,
                before_join: r.missed_before_first,
                reader_qos: r.qos.describe(),
                published,
                published_by,
                never_sent,
            })
            .collect();
        let seen: HashSet<&str> = self
            .readers
            .iter()
            .map(|r| r.topic.as_str())
            .chain(self.skipped.keys().map(|s| s.as_str()))
            .collect();
        let never_seen = self.config.selection.never_seen(|t| seen.contains(t));
        let summary = RecordSummary {
            topics,
            skipped: self.skipped.values().cloned().collect(),
            never_seen,
            max_backlog: self.max_backlog,
            elapsed: t0.elapsed(),
            metadata,
        };
        drop(std::mem::take(&mut self.readers));
        Ok(summary)
    }

    /// Takes every available sample of reader `i` and hands it to the writer thread.
    fn drain(&mut self, i: usize) {
        let Some(tx) = self.tx.as_ref() else { return };
        let r = &mut self.readers[i];
        r.reader.drain_read_notifications();
        let mut errors = 0;
        let mut status_changed = false;
        loop {
            match r.reader.try_take_one() {
                Ok(Some(dcc)) => {
                    let log_ns = timestamp_nanos(dcc.receive_instant);
                    let publish_ns = dcc
                        .write_options
                        .source_timestamp()
                        .map(timestamp_nanos)
                        .unwrap_or(log_ns);
                    let sn = i64::from(dcc.sequence_number);
                    match r.last_sn.insert(dcc.writer_guid, sn) {
                        Some(last) if sn > last + 1 => {
                            r.missed += (sn - last - 1) as u64;
                            status_changed = true;
                        }
                        Some(_) => {}
                        None => {
                            r.missed_before_first += (sn - 1).max(0) as u64;
                            status_changed = true;
                        }
                    }
                    let data = dcc.into_value().0;
                    r.received += 1;
                    r.bytes += data.len() as u64;
                    if tx
                        .send(Cmd::Msg {
                            idx: i,
                            log_ns,
                            publish_ns,
                            data,
                        })
                        .is_err()
                    {
                        return; // the writer stopped (its error is reported at the end)
                    }
                }
                Ok(None) => break,
                Err(e) => {
                    r.errors += 1;
                    errors += 1;
                    if r.errors <= 3 {
                        let msg = format!("{}: a sample could not be taken: {e:?}", r.topic);
                        (self.log)("WARN", &msg);
                    }
                    if errors > 64 {
                        break;
                    }
                }
            }
        }
        self.max_backlog = self.max_backlog.max(tx.len());
        if status_changed {
            if let Some(s) = self.status.as_mut() {
                s.mark();
            }
        }
    }

    /// Looks at the discovered writers: subscribes to new selected topics, warns about
    /// writers a reader cannot match.
    fn scan(&mut self, poll: &Poll) -> Result<(), RecorderError> {
        if self.failed.load(Ordering::Acquire) {
            return Ok(());
        }
        // topic -> (dds type names, [(writer guid, offered qos)])
        let mut topics: BTreeMap<String, SeenTopic> = BTreeMap::new();
        for w in self.dp.discovered_writers() {
            let p = &w.publication_topic_data;
            if p.key.to_bytes()[..12] == self.own_prefix {
                continue;
            }
            let Some(name) = ros_topic_name(&p.topic_name) else {
                continue;
            };
            if !self.config.selection.selects(&name) {
                continue;
            }
            let e = topics.entry(name).or_default();
            if !e.0.contains(&p.type_name) {
                e.0.push(p.type_name.clone());
            }
            e.1.push((p.key, offered_profile(&w)));
        }
        for (name, (dds_types, writers)) in topics {
            if self.skipped.contains_key(&name) {
                continue;
            }
            if let Some(i) = self.readers.iter().position(|r| r.topic == name) {
                self.check_new_writers(i, &writers);
                continue;
            }
            if dds_types.len() > 1 {
                self.skip(
                    &name,
                    &dds_types.join(", "),
                    "publishers disagree on the type",
                );
                continue;
            }
            let dds_type = &dds_types[0];
            let Some(type_name) = ros_type_name(dds_type) else {
                self.skip(&name, dds_type, "not a ROS 2 message type name");
                continue;
            };
            let def = match self.definitions.resolve(&type_name) {
                Ok(d) => d,
                Err(reason) => {
                    self.skip(&name, &type_name, &reason);
                    continue;
                }
            };
            let offers: Vec<QosProfile> = writers.iter().map(|(_, q)| q.clone()).collect();
            let qos =
                ReaderQos::for_offers(&offers, self.config.queue_depth, self.config.best_effort);
            let topic = self
                .dp
                .create_topic(
                    dds_topic_name(&name),
                    dds_type.clone(),
                    &qos.policies(),
                    TopicKind::NoKey,
                )
                .map_err(RecorderError::dds)?;
            let mut reader = self
                .subscriber
                .create_simple_datareader_no_key::<RawSample, RawAdapter>(
                    &topic,
                    Some(qos.policies()),
                )
                .map_err(RecorderError::dds)?;
            let idx = self.readers.len();
            poll.registry()
                .register(&mut reader, Token(idx), Interest::READABLE)
                .map_err(RecorderError::dds)?;
            if let Some(tx) = &self.tx {
                let _ = tx.send(Cmd::Topic {
                    name: name.clone(),
                    type_name: type_name.clone(),
                    definition: def.text,
                    type_hash: def.type_hash,
                    qos_yaml: qos_profiles_to_yaml(&offers),
                });
            }
            self.info(&format!(
                "subscribed to {name} [{type_name}] ({}; {} publisher(s); definition from {})",
                qos.describe(),
                writers.len(),
                def.source
            ));
            if let Some(s) = self.status.as_mut() {
                s.mark();
            }
            self.readers.push(ReaderSlot {
                topic: name,
                type_name,
                reader,
                qos,
                received: 0,
                bytes: 0,
                errors: 0,
                writers: writers.iter().map(|(g, _)| *g).collect(),
                last_sn: HashMap::new(),
                missed: 0,
                missed_before_first: 0,
            });
            self.drain(idx);
        }
        Ok(())
    }

    fn check_new_writers(&mut self, i: usize, writers: &[(GUID, QosProfile)]) {
        let mut msgs = vec![];
        let r = &mut self.readers[i];
        for (g, q) in writers {
            if r.writers.insert(*g) && !r.qos.matches(q) {
                msgs.push(format!(
                    "{}: a new publisher offers {} / {}, which the recorder's reader ({}) cannot match: its messages are not recorded",
                    r.topic,
                    q.reliability,
                    q.durability,
                    r.qos.describe()
                ));
            }
        }
        for m in msgs {
            self.warn(&m);
        }
    }

    fn skip(&mut self, topic: &str, type_name: &str, reason: &str) {
        if self.warned.insert(topic.to_string()) {
            self.warn(&format!("not recording {topic} [{type_name}]: {reason}"));
        }
        self.skipped.insert(
            topic.to_string(),
            SkippedTopic {
                topic: topic.to_string(),
                type_name: type_name.to_string(),
                reason: reason.to_string(),
            },
        );
    }
}

fn describe_selection(c: &RecorderConfig) -> String {
    let s = &c.selection;
    let mut parts = vec![];
    if s.all {
        parts.push("all topics".to_string());
    }
    if !s.topics.is_empty() {
        parts.push(format!("topics {}", s.topics.join(", ")));
    }
    if let Some(r) = &s.regex {
        parts.push(format!("regex {}", r.as_str()));
    }
    if let Some(r) = &s.exclude {
        parts.push(format!("excluding {}", r.as_str()));
    }
    parts.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rtps_timestamps_to_nanos() {
        // 1.5 s: seconds 1, fraction 2^31
        let t = Timestamp::from_ticks((1u64 << 32) | (1u64 << 31));
        assert_eq!(timestamp_nanos(t), 1_500_000_000);
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos() as u64;
        let got = timestamp_nanos(Timestamp::now());
        assert!(got.abs_diff(now) < 50_000_000, "{got} vs {now}");
    }
}

//! The recorder as a component inside a container (rosbag2's recorder in a component container):
//! it takes every selected topic its container's publishers publish from the container's
//! recording tap ([`coop_runtime::record_tap`]), in memory, with no DDS hop; its own thread
//! serialises each message once and writes the bag.
//!
//! Lifetime: [`ContainerRecorder::start`] before the container's other nodes are built (their
//! publishers get their taps when they are created); [`ContainerRecorder::finish`] after every
//! other node ended, so the bag holds every message they published. The summary counts, per
//! topic, what was published and what is in the bag: in lockstep (`queue_full:=wait`) nothing is
//! missing; in realtime (`queue_full:=drop`) a full queue drops and the count says how many.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

use coop_msgs::bag::{qos_profiles_to_yaml, BagError, BagMetadata, BagWriter, TopicId};
use coop_runtime::record_tap::{RecordHub, TapOptions, TapSource, WhenFull, IDLE_POLL};
use coop_runtime::Container;

use crate::config::RecorderConfig;
use crate::definitions::Definitions;
use crate::discovery::profile_of_qos;
use crate::errors::RecorderError;
use crate::recorder::{loss_entries, open_bag, LogFn, RecordSummary, SkippedTopic, TopicSummary};
use crate::summary::PublishedBy;

/// A recorder running in a container.
pub struct ContainerRecorder {
    config: RecorderConfig,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<Written, BagError>>>,
    hub: Arc<RecordHub>,
    t0: Instant,
    log: LogFn,
}

/// What the writer thread did.
struct Written {
    metadata: BagMetadata,
    /// Topics not recorded (their type has no definition), with the reason.
    skipped: Vec<SkippedTopic>,
    /// Messages each tapped topic had in the bag, by topic index.
    taken: Vec<u64>,
    bytes: Vec<u64>,
}

impl ContainerRecorder {
    /// Creates the bag (an unwritable or non-empty output is an error naming the path), installs
    /// the container's recording tap and starts the writer thread.
    pub fn start(
        container: &Container,
        config: RecorderConfig,
        log: LogFn,
    ) -> Result<ContainerRecorder, RecorderError> {
        let (definitions, bag) = open_bag(&config)?;
        let selection = config.selection.clone();
        let hub = container.record_tap(TapOptions {
            selects: Box::new(move |t| selection.selects(t)),
            depth: config.queue_depth.max(1) as usize,
            when_full: config.queue_full,
        })?;
        let stop = Arc::new(AtomicBool::new(false));
        let (h, s) = (Arc::clone(&hub), Arc::clone(&stop));
        let thread = std::thread::Builder::new()
            .name("coop_bag_tap".into())
            .spawn(move || write_loop(bag, &h, &s, &definitions))
            .map_err(|e| RecorderError::Dds(format!("cannot start the writer thread: {e}")))?;
        log(
            "INFO",
            &format!(
                "recording in memory into {} (when a topic's batch of {} is full: {})",
                config.output.display(),
                config.queue_depth,
                match config.queue_full {
                    WhenFull::Wait => "the publisher waits",
                    WhenFull::Drop => "the message is dropped and counted",
                }
            ),
        );
        Ok(ContainerRecorder {
            config,
            stop,
            thread: Some(thread),
            hub,
            t0: Instant::now(),
            log,
        })
    }

    /// The bag folder.
    pub fn output(&self) -> &PathBuf {
        &self.config.output
    }

    /// Takes what is still queued, finishes the bag (summary, index, `metadata.yaml`), writes
    /// the summary file and returns the counts. Call it once every publisher of the container
    /// stopped publishing.
    pub fn finish(mut self) -> Result<RecordSummary, RecorderError> {
        self.stop.store(true, Ordering::Release);
        let written = self
            .thread
            .take()
            .expect("writer thread")
            .join()
            .map_err(|_| RecorderError::Dds("the bag writer thread panicked".into()))?
            .map_err(|e| RecorderError::Bag {
                dir: self.config.output.clone(),
                source: e,
            })?;
        let sources = self.hub.sources();
        let skipped: Vec<&str> = written.skipped.iter().map(|s| s.topic.as_str()).collect();
        let topics = sources
            .iter()
            .enumerate()
            .filter(|(_, s)| !skipped.contains(&s.topic()))
            .map(|(i, s)| {
                let c = s.counts();
                TopicSummary {
                    topic: s.topic().to_string(),
                    type_name: s.type_name().to_string(),
                    received: written.taken.get(i).copied().unwrap_or(0),
                    written: written
                        .metadata
                        .topics
                        .iter()
                        .find(|t| t.name == s.topic())
                        .map_or(0, |t| t.message_count),
                    bytes: written.bytes.get(i).copied().unwrap_or(0),
                    errors: s.failed(),
                    missed: c.dropped,
                    before_join: 0,
                    published_by: PublishedBy::Container,
                    never_sent: 0,
                    reader_qos: format!(
                        "in memory (container tap, {} when full; waited {} times)",
                        match self.config.queue_full {
                            WhenFull::Wait => "wait",
                            WhenFull::Drop => "drop",
                        },
                        c.waited
                    ),
                    published: c.published,
                }
            })
            .collect();
        let never_seen = self
            .config
            .selection
            .never_seen(|t| sources.iter().any(|s| s.topic() == t));
        let summary = RecordSummary {
            metadata: written.metadata,
            topics,
            skipped: written.skipped,
            never_seen,
            max_backlog: 0,
            elapsed: self.t0.elapsed(),
        };
        (self.log)("INFO", summary.report(&self.config.output).trim_end());
        summary.write_json(
            self.config.summary_file.as_deref(),
            &self.config.output,
            "container",
        )?;
        Ok(summary)
    }
}

impl Drop for ContainerRecorder {
    fn drop(&mut self) {
        // not finished (a failed start of the container): let the thread close the bag
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// One tapped topic on the writer thread.
struct Channel {
    source: Arc<dyn TapSource>,
    /// None: not recorded (no definition for its type); its queue is still emptied.
    id: Option<TopicId>,
    taken: u64,
    bytes: u64,
}

/// The writer thread: adds each new topic to the bag, takes every queue in turn, sleeps
/// [`IDLE_POLL`] when all were empty, flushes a chunk at least every `flush_interval`; after
/// `stop`, one last round over every queue and the bag is finished.
fn write_loop(
    mut bag: BagWriter,
    hub: &RecordHub,
    stop: &AtomicBool,
    definitions: &Definitions,
) -> Result<Written, BagError> {
    // however the loop ends (finished, or a write error), no publisher waits for it any more
    struct CloseTaps<'a>(&'a RecordHub);
    impl Drop for CloseTaps<'_> {
        fn drop(&mut self) {
            for s in self.0.sources() {
                s.close();
            }
        }
    }
    let _close = CloseTaps(hub);
    let mut channels: Vec<Channel> = vec![];
    let mut skipped = vec![];
    let mut buf = Vec::with_capacity(4096);
    loop {
        let stopping = stop.load(Ordering::Acquire);
        for source in hub.sources_from(channels.len()) {
            let id = match definitions.resolve(source.type_name()) {
                Ok(def) => {
                    let qos: Vec<_> = source
                        .offered_qos()
                        .iter()
                        .map(|q| profile_of_qos(&q.into()))
                        .collect();
                    Some(bag.add_topic_with_hash(
                        source.topic(),
                        source.type_name(),
                        &def.text,
                        &qos_profiles_to_yaml(&qos),
                        &def.type_hash,
                    )?)
                }
                Err(reason) => {
                    skipped.push(SkippedTopic {
                        topic: source.topic().to_string(),
                        type_name: source.type_name().to_string(),
                        reason,
                    });
                    None
                }
            };
            channels.push(Channel {
                source,
                id,
                taken: 0,
                bytes: 0,
            });
        }
        let mut n = 0;
        let mut error = None;
        for c in channels.iter_mut() {
            let (id, taken, bytes) = (c.id, &mut c.taken, &mut c.bytes);
            n += c.source.drain(&mut buf, &mut |t, data| {
                *taken += 1;
                *bytes += data.len() as u64;
                match id.map(|id| bag.write_id(id, t, t, data)) {
                    Some(Err(e)) => {
                        error = Some(e);
                        false
                    }
                    _ => true,
                }
            });
            if let Some(e) = error.take() {
                return Err(e);
            }
        }
        if n == 0 {
            if stopping {
                break;
            }
            bag.flush_if_due()?;
            std::thread::sleep(IDLE_POLL);
        }
    }
    for c in &channels {
        let counts = c.source.counts();
        for (key, value) in loss_entries(
            c.source.topic(),
            counts.published,
            counts.published.saturating_sub(c.taken),
        ) {
            bag.set_custom_data(&key, &value);
        }
    }
    let taken = channels.iter().map(|c| c.taken).collect();
    let bytes = channels.iter().map(|c| c.bytes).collect();
    Ok(Written {
        metadata: bag.finish()?,
        skipped,
        taken,
        bytes,
    })
}

//! What a recording says of itself at the end: per topic the messages in the bag, those each writer
//! published (from its sequence numbers or the container's counts), those it published before the
//! recorder joined, and those lost after; the topics it skipped, and why. Written as JSON
//! (`summary_file`) and into `metadata.yaml`'s `custom_data`.

use std::time::Duration;

use coop_msgs::bag::BagMetadata;

use crate::errors::RecorderError;

/// One recorded topic at the end.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicSummary {
    pub topic: String,
    pub type_name: String,
    /// Samples taken from DDS.
    pub received: u64,
    /// Messages in the bag.
    pub written: u64,
    /// Payload bytes taken from DDS.
    pub bytes: u64,
    /// Samples that could not be taken (unsupported representation).
    pub errors: u64,
    /// Samples the publishers sent that never reached the recorder: from DDS, the gaps in each
    /// writer's sequence numbers, those before the first sample taken included (best effort
    /// losses, a keep-last publisher that overwrote them before they were delivered, samples
    /// written before the recorder's reader matched); in a container, the messages dropped at a
    /// full queue.
    pub missed: u64,
    /// Of `missed`, the samples each writer wrote before the first one the recorder took (from DDS:
    /// written before the recorder's reader matched, as a late-joining `ros2 bag record` misses them); the
    /// rest of `missed` was lost after the recorder had joined. 0 in a container (it joins first).
    pub before_join: u64,
    /// Reader QoS used.
    pub reader_qos: String,
    /// Messages the publishers published: counted by the publishers themselves in a container
    /// ([`crate::component`]) or, from DDS, in their processes' reports ([`PublishedBy`]); else
    /// the sum over the writers of the newest sequence number seen (each writer numbers its
    /// samples from 1), a lower bound when the last samples were lost too.
    pub published: u64,
    /// Who counted `published`.
    pub published_by: PublishedBy,
    /// Of `published`, the messages that were never on DDS: published while no reader outside the
    /// publisher's process existed (counted by the publishers; 0 otherwise). Not in the bag, not lost
    /// by it: no process could have received them.
    pub never_sent: u64,
}

/// Who counted a topic's published messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PublishedBy {
    /// The publishers of the recorder's own container, in memory ([`crate::component`]): exact.
    Container,
    /// The team's processes, each counting its own publishes ([`coop_runtime::published`], the
    /// recorder's `publisher_counts`): exact.
    Publishers,
    /// The sum over the writers of the newest DDS sequence number the recorder took: a lower
    /// bound when the last samples were lost too.
    SequenceNumbers,
}

impl PublishedBy {
    pub fn as_str(self) -> &'static str {
        match self {
            PublishedBy::Container => "container",
            PublishedBy::Publishers => "publishers",
            PublishedBy::SequenceNumbers => "sequence numbers",
        }
    }
}

impl TopicSummary {
    /// Messages sent that are not in the bag (published, less those never sent).
    pub fn missing(&self) -> u64 {
        self.published
            .saturating_sub(self.never_sent)
            .saturating_sub(self.written)
    }
}

/// A selected topic that was not recorded, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedTopic {
    pub topic: String,
    pub type_name: String,
    pub reason: String,
}

/// What a recording did.
#[derive(Debug, Clone)]
pub struct RecordSummary {
    pub metadata: BagMetadata,
    pub topics: Vec<TopicSummary>,
    pub skipped: Vec<SkippedTopic>,
    /// Requested topics that never appeared.
    pub never_seen: Vec<String>,
    /// Largest number of messages waiting for the writer thread.
    pub max_backlog: usize,
    pub elapsed: Duration,
}

impl RecordSummary {
    /// Human-readable report (one line per topic).
    pub fn report(&self, dir: &std::path::Path) -> String {
        let mut s = format!(
            "recorded {} messages on {} topics in {:.2} s into {} (max writer backlog {} messages)\n",
            self.metadata.message_count,
            self.topics.len(),
            self.elapsed.as_secs_f64(),
            dir.display(),
            self.max_backlog
        );
        for t in &self.topics {
            s.push_str(&format!(
                "  {} [{}]: {} messages of {} published (counted by the {}; {} never sent), {} missing ({} received, {} bytes, {} errors, {} missed; reader {})\n",
                t.topic,
                t.type_name,
                t.written,
                t.published,
                t.published_by.as_str(),
                t.never_sent,
                t.missing(),
                t.received,
                t.bytes,
                t.errors,
                t.missed,
                t.reader_qos
            ));
        }
        for t in &self.skipped {
            s.push_str(&format!(
                "  skipped {} [{}]: {}\n",
                t.topic, t.type_name, t.reason
            ));
        }
        for t in &self.never_seen {
            s.push_str(&format!("  {t}: no publisher appeared, nothing recorded\n"));
        }
        s
    }
}

impl RecordSummary {
    /// Messages missing from the bag over every topic.
    pub fn missing(&self) -> u64 {
        self.topics.iter().map(|t| t.missing()).sum()
    }

    /// The per-topic counts as JSON (the `summary_file`): what a run's analysis checks the bag
    /// against.
    pub fn to_json(&self, dir: &std::path::Path, source: &str) -> serde_json::Value {
        let topics: Vec<serde_json::Value> = self
            .topics
            .iter()
            .map(|t| {
                serde_json::json!({
                    "topic": t.topic,
                    "type": t.type_name,
                    "published": t.published,
                    "published_by": t.published_by.as_str(),
                    "never_sent": t.never_sent,
                    "in_bag": t.written,
                    "missing": t.missing(),
                    "received": t.received,
                    "dropped": t.missed,
                    "before_join": t.before_join,
                    "lost_after_join": t.missed - t.before_join,
                    "errors": t.errors,
                    "reader": t.reader_qos,
                })
            })
            .collect();
        let skipped: Vec<serde_json::Value> = self
            .skipped
            .iter()
            .map(|t| serde_json::json!({"topic": t.topic, "type": t.type_name, "reason": t.reason}))
            .collect();
        serde_json::json!({
            "bag": dir.display().to_string(),
            "source": source,
            "messages": self.metadata.message_count,
            "missing": self.missing(),
            "elapsed_s": self.elapsed.as_secs_f64(),
            "max_backlog": self.max_backlog,
            "topics": topics,
            "skipped": skipped,
            "never_seen": self.never_seen,
        })
    }

    /// Writes [`Self::to_json`] to `file` (when given).
    pub fn write_json(
        &self,
        file: Option<&std::path::Path>,
        dir: &std::path::Path,
        source: &str,
    ) -> Result<(), RecorderError> {
        let Some(file) = file else { return Ok(()) };
        let text = serde_json::to_string_pretty(&self.to_json(dir, source)).unwrap_or_default();
        std::fs::write(file, text + "\n").map_err(|e| RecorderError::SummaryFile {
            path: file.to_path_buf(),
            reason: e.to_string(),
        })
    }
}

/// The `custom_data` entries of `metadata.yaml` that say what a topic's bag lacks:
/// `published:TOPIC` and `missing:TOPIC` (rosbag2's metadata has message counts only); `missing` is
/// what was sent and is not in the bag ([`TopicSummary::missing`]).
pub fn loss_entries(topic: &str, published: u64, missing: u64) -> [(String, String); 2] {
    [
        (format!("published:{topic}"), published.to_string()),
        (format!("missing:{topic}"), missing.to_string()),
    ]
}

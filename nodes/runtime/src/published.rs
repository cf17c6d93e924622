//! What a container's publishers published, per topic: the publishers' side of a bag's loss count.
//!
//! A recorder that takes a team's topics from DDS sees each writer's sequence numbers, so it can
//! count the gaps between the samples it took, but not the samples after the last one it took
//! (written while it was starved of CPU, or as it stopped): its count is a lower bound. The
//! publishers know exactly. Every [`crate::Publisher`] counts, per topic, its `publish` calls and,
//! of those, the ones written to DDS ([`TopicCounter`]: two relaxed atomic adds, nothing allocated,
//! nothing locked; the DDS count equals the writer's newest sequence number). A publish that goes
//! to no DDS writer (a volatile topic with no reader outside the container yet: in-memory delivery
//! only) reached nobody outside the process: a recorder over DDS lacks it as every other process
//! does, and the recorder says so apart (`never_sent`) from what it lost. With
//! `COOP_PUBLISHED_REPORT=DIR` each [`crate::Container::close`] writes the container's counts so far
//! to `DIR/published_<pid>.json` (the last close of a container, after its last node stopped
//! publishing, leaves the final counts). A recorder stopped after the team reads them back
//! ([`read_reports`]) and counts what its bag lacks exactly.
//!
//! Not counted here: what ros2_client's own writers publish (`/rosout`, `/parameter_events`);
//! a recorder keeps counting those from sequence numbers.
//!
//! ```
//! use std::sync::atomic::Ordering::Relaxed;
//! use coop_runtime::published::{read_reports, write_report, PublishedCounts, Reported};
//! let dir = std::env::temp_dir().join(format!("coop_published_doc_{}", std::process::id()));
//! let counts = PublishedCounts::default();
//! let c = counts.counter("/object/pose", "geometry_msgs/msg/PoseStamped");
//! c.published.fetch_add(3, Relaxed); // three publishes, two of them on DDS
//! c.on_dds.fetch_add(2, Relaxed);
//! counts.counter("/object/pose", "geometry_msgs/msg/PoseStamped").published.fetch_add(1, Relaxed);
//! write_report(&dir, 7, &counts.snapshot()).unwrap();
//! let all = read_reports(&dir).unwrap();
//! let want = Reported { published: 4, on_dds: 2, writers: 2 };
//! assert_eq!(all.topics["/object/pose"], want);
//! assert_eq!(all.files, 1);
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Environment variable naming the directory of the counts.
pub const ENV_REPORT: &str = "COOP_PUBLISHED_REPORT";

/// Prefix of a report file's name (`published_<pid>.json`).
const FILE_PREFIX: &str = "published_";

/// A container's per-topic publish counters: one per topic, shared by the topic's publishers.
#[derive(Default)]
pub struct PublishedCounts {
    topics: Mutex<Vec<TopicEntry>>,
}

/// One topic's counters and the publishers made on it.
struct TopicEntry {
    topic: String,
    type_name: &'static str,
    writers: u32,
    counter: Arc<TopicCounter>,
}

/// The counters a topic's publishers add to.
#[derive(Default, Debug)]
pub struct TopicCounter {
    /// `publish` calls.
    pub published: AtomicU64,
    /// Of those, the messages written to DDS.
    pub on_dds: AtomicU64,
}

/// One topic's counts at a moment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicCount {
    pub topic: String,
    pub type_name: String,
    /// Messages this container's publishers published on the topic.
    pub published: u64,
    /// Of those, the messages written to DDS.
    pub on_dds: u64,
    /// Publishers made on the topic (each a DDS writer): a reader that heard more writers than
    /// the reports name heard someone who does not count.
    pub writers: u32,
}

impl PublishedCounts {
    /// The counters of `topic` for a new publisher (made at the topic's first publisher; called
    /// when a publisher is made, not on the publish path).
    pub fn counter(&self, topic: &str, type_name: &'static str) -> Arc<TopicCounter> {
        let mut t = self.topics.lock().unwrap();
        if let Some(e) = t.iter_mut().find(|e| e.topic == topic) {
            e.writers += 1;
            return Arc::clone(&e.counter);
        }
        let counter = Arc::new(TopicCounter::default());
        t.push(TopicEntry {
            topic: topic.to_string(),
            type_name,
            writers: 1,
            counter: Arc::clone(&counter),
        });
        counter
    }

    /// Every topic's counts now, in the order the topics got their first publisher.
    pub fn snapshot(&self) -> Vec<TopicCount> {
        self.topics
            .lock()
            .unwrap()
            .iter()
            .map(|e| TopicCount {
                topic: e.topic.clone(),
                type_name: e.type_name.to_string(),
                published: e.counter.published.load(Ordering::Relaxed),
                on_dds: e.counter.on_dds.load(Ordering::Relaxed),
                writers: e.writers,
            })
            .collect()
    }
}

/// Writes `counts` as `dir/published_<pid>.json` (replacing an earlier report of the same process;
/// written to a temporary name and renamed, so a reader never sees half a file). Creates `dir`.
pub fn write_report(dir: &Path, pid: u32, counts: &[TopicCount]) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let topics: serde_json::Map<String, serde_json::Value> = counts
        .iter()
        .map(|c| {
            (
                c.topic.clone(),
                serde_json::json!({
                    "type": c.type_name,
                    "published": c.published,
                    "on_dds": c.on_dds,
                    "writers": c.writers,
                }),
            )
        })
        .collect();
    let text = serde_json::to_string_pretty(&serde_json::json!({"pid": pid, "topics": topics}))
        .expect("counts serialise");
    let path = dir.join(format!("{FILE_PREFIX}{pid}.json"));
    let tmp = dir.join(format!(".{FILE_PREFIX}{pid}.json.tmp"));
    std::fs::write(&tmp, text + "\n")?;
    std::fs::rename(&tmp, &path)?;
    Ok(path)
}

/// The reports of a directory, summed per topic.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PublishedReports {
    /// Topic -> what every reporting process counted of it.
    pub topics: BTreeMap<String, Reported>,
    /// Report files read.
    pub files: usize,
}

/// One topic's counts summed over the reporting processes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reported {
    pub published: u64,
    pub on_dds: u64,
    pub writers: u32,
}

/// Reads every `published_<pid>.json` of `dir` and sums the counts per topic; an error names the
/// file and the reason (a missing directory is no reports, not an error).
pub fn read_reports(dir: &Path) -> Result<PublishedReports, String> {
    let mut out = PublishedReports::default();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(format!("{}: {e}", dir.display())),
    };
    for e in entries {
        let path = e.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if !(name.starts_with(FILE_PREFIX) && name.ends_with(".json")) {
            continue;
        }
        let bad = |reason: String| format!("{}: {reason}", path.display());
        let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let topics = v["topics"]
            .as_object()
            .ok_or_else(|| bad("no \"topics\" object".into()))?;
        for (topic, t) in topics {
            let count = |key: &str| {
                t[key]
                    .as_u64()
                    .ok_or_else(|| bad(format!("{topic}: no \"{key}\" count")))
            };
            let e = out.topics.entry(topic.clone()).or_default();
            e.published += count("published")?;
            e.on_dds += count("on_dds")?;
            e.writers += count("writers")? as u32;
        }
        out.files += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("coop_published_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn count(topic: &str, published: u64, on_dds: u64, writers: u32) -> TopicCount {
        TopicCount {
            topic: topic.into(),
            type_name: "std_msgs/msg/String".into(),
            published,
            on_dds,
            writers,
        }
    }

    #[test]
    fn reports_of_several_processes_sum_per_topic_and_a_rewrite_replaces() {
        let d = dir("sum");
        write_report(&d, 1, &[count("/a", 4, 4, 1)]).unwrap();
        write_report(&d, 1, &[count("/a", 10, 9, 1)]).unwrap(); // the same process later: replaces
        write_report(&d, 2, &[count("/a", 5, 5, 1), count("/b", 1, 0, 3)]).unwrap();
        std::fs::write(d.join("other.json"), "not ours").unwrap();
        let r = read_reports(&d).unwrap();
        assert_eq!(r.files, 2);
        let reported = |published, on_dds, writers| Reported {
            published,
            on_dds,
            writers,
        };
        assert_eq!(r.topics["/a"], reported(15, 14, 2));
        assert_eq!(r.topics["/b"], reported(1, 0, 3));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_malformed_report_is_an_error_naming_it_and_no_directory_is_no_reports() {
        let d = dir("bad");
        assert_eq!(read_reports(&d).unwrap(), PublishedReports::default());
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("published_9.json"),
            "{\"topics\": {\"/a\": {\"published\": 1, \"writers\": 1}}}",
        )
        .unwrap();
        let e = read_reports(&d).unwrap_err();
        assert!(
            e.contains("published_9.json") && e.contains("/a") && e.contains("on_dds"),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn one_counter_per_topic() {
        let c = PublishedCounts::default();
        let x = c.counter("/x", "t");
        let y = c.counter("/x", "t");
        x.published.fetch_add(1, Ordering::Relaxed);
        y.published.fetch_add(1, Ordering::Relaxed);
        y.on_dds.fetch_add(1, Ordering::Relaxed);
        let s = c.snapshot();
        assert_eq!(
            (s.len(), s[0].published, s[0].on_dds, s[0].writers),
            (1, 2, 1, 2)
        );
    }
}

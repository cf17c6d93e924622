//! What a container's publishers wrote to DDS, per topic: the writers' side of a bag's loss count.
//!
//! A recorder that takes a team's topics from DDS sees each writer's sequence numbers, so it can
//! count the gaps between the samples it took, but not the samples after the last one it took
//! (written while it was starved of CPU, or as it stopped): its count is a lower bound. The writers
//! know exactly how many samples they wrote. Every [`crate::Publisher`] counts its successful DDS
//! writes in its topic's [`PublishedCounts`] counter (one relaxed atomic add, nothing allocated,
//! nothing locked: each writer's newest sequence number, summed per topic), and with
//! `COOP_PUBLISHED_REPORT=DIR` each [`crate::Container::close`] writes the container's counts so far
//! to `DIR/published_<pid>.json` (the last close of a container, after its last node stopped
//! publishing, leaves the final counts). A recorder stopped after the team reads them back
//! ([`read_reports`]) and counts what its bag lacks exactly.
//!
//! A publish that goes to no DDS writer (a volatile topic with no reader outside the container:
//! in-memory delivery only, nobody on DDS could have received it) is not counted: a recorder over
//! DDS lacks it by construction, as every other process does.
//!
//! Not counted here: what ros2_client's own writers publish (`/rosout`, `/parameter_events`);
//! a recorder keeps counting those from sequence numbers.
//!
//! ```
//! use coop_runtime::published::{read_reports, write_report, PublishedCounts};
//! let dir = std::env::temp_dir().join(format!("coop_published_doc_{}", std::process::id()));
//! let counts = PublishedCounts::default();
//! let c = counts.counter("/object/pose", "geometry_msgs/msg/PoseStamped");
//! c.fetch_add(3, std::sync::atomic::Ordering::Relaxed);
//! counts.counter("/object/pose", "geometry_msgs/msg/PoseStamped").fetch_add(2, std::sync::atomic::Ordering::Relaxed);
//! write_report(&dir, 7, &counts.snapshot()).unwrap();
//! let all = read_reports(&dir).unwrap();
//! assert_eq!(all.topics["/object/pose"], (5, 2)); // 5 messages, 2 publishers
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
    topics: Mutex<Vec<TopicCounter>>,
}

/// One topic's counter and the publishers made on it.
struct TopicCounter {
    topic: String,
    type_name: &'static str,
    writers: u32,
    count: Arc<AtomicU64>,
}

/// One topic's count at a moment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicCount {
    pub topic: String,
    pub type_name: String,
    /// Messages this container's publishers wrote to DDS on the topic.
    pub published: u64,
    /// Publishers made on the topic (each a DDS writer): a reader that heard more writers than
    /// the reports name heard someone who does not count.
    pub writers: u32,
}

impl PublishedCounts {
    /// The counter of `topic` for a new publisher (made at the topic's first publisher; called
    /// when a publisher is made, not on the publish path).
    pub fn counter(&self, topic: &str, type_name: &'static str) -> Arc<AtomicU64> {
        let mut t = self.topics.lock().unwrap();
        if let Some(c) = t.iter_mut().find(|c| c.topic == topic) {
            c.writers += 1;
            return Arc::clone(&c.count);
        }
        let count = Arc::new(AtomicU64::new(0));
        t.push(TopicCounter {
            topic: topic.to_string(),
            type_name,
            writers: 1,
            count: Arc::clone(&count),
        });
        count
    }

    /// Every topic's count now, in the order the topics got their first publisher.
    pub fn snapshot(&self) -> Vec<TopicCount> {
        self.topics
            .lock()
            .unwrap()
            .iter()
            .map(|c| TopicCount {
                topic: c.topic.clone(),
                type_name: c.type_name.to_string(),
                published: c.count.load(Ordering::Relaxed),
                writers: c.writers,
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
                serde_json::json!({"type": c.type_name, "published": c.published, "writers": c.writers}),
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
    /// Topic -> (messages written to DDS by every reporting process, their writers).
    pub topics: BTreeMap<String, (u64, u32)>,
    /// Report files read.
    pub files: usize,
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
            let n = t["published"]
                .as_u64()
                .ok_or_else(|| bad(format!("{topic}: no \"published\" count")))?;
            let w = t["writers"]
                .as_u64()
                .ok_or_else(|| bad(format!("{topic}: no \"writers\" count")))?;
            let e = out.topics.entry(topic.clone()).or_default();
            e.0 += n;
            e.1 += w as u32;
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

    #[test]
    fn reports_of_several_processes_sum_per_topic_and_a_rewrite_replaces() {
        let d = dir("sum");
        let a = |n| TopicCount {
            topic: "/a".into(),
            type_name: "std_msgs/msg/String".into(),
            published: n,
            writers: 1,
        };
        write_report(&d, 1, &[a(4)]).unwrap();
        write_report(&d, 1, &[a(10)]).unwrap(); // the same process later: replaces
        write_report(
            &d,
            2,
            &[
                a(5),
                TopicCount {
                    topic: "/b".into(),
                    type_name: "std_msgs/msg/String".into(),
                    published: 1,
                    writers: 3,
                },
            ],
        )
        .unwrap();
        std::fs::write(d.join("other.json"), "not ours").unwrap();
        let r = read_reports(&d).unwrap();
        assert_eq!(r.files, 2);
        assert_eq!(r.topics["/a"], (15, 2));
        assert_eq!(r.topics["/b"], (1, 3));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_malformed_report_is_an_error_naming_it_and_no_directory_is_no_reports() {
        let d = dir("bad");
        assert_eq!(read_reports(&d).unwrap(), PublishedReports::default());
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("published_9.json"),
            "{\"topics\": {\"/a\": {\"writers\": 1}}}",
        )
        .unwrap();
        let e = read_reports(&d).unwrap_err();
        assert!(e.contains("published_9.json") && e.contains("/a"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn one_counter_per_topic() {
        let c = PublishedCounts::default();
        let x = c.counter("/x", "t");
        let y = c.counter("/x", "t");
        x.fetch_add(1, Ordering::Relaxed);
        y.fetch_add(1, Ordering::Relaxed);
        assert_eq!(c.snapshot()[0].published, 2);
        assert_eq!(c.snapshot()[0].writers, 2);
        assert_eq!(c.snapshot().len(), 1);
    }
}

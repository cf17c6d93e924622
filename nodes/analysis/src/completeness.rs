//! Is the bag complete? The recorder's per-topic counts (its `summary_file`: what the publishers
//! published, what it put in the bag) held against what the analysis read from the bag.
//!
//! A run's report then says, per topic, how many messages were published and how many are in the
//! bag, and warns about every message missing, instead of analysing a bag that silently lacks
//! part of the run.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::errors::AnalysisError;
use crate::recording::TopicSummary;

/// One topic: published, in the bag (by the recorder's count and by the bag's own summary).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TopicCompleteness {
    pub topic: String,
    #[serde(rename = "type")]
    pub type_name: String,
    /// Messages the publishers published (counted by them in a container or in their processes'
    /// reports; else from DDS sequence numbers, for a recorder in another process).
    pub published: u64,
    /// Of those, published before any reader outside the publisher existed (no process could have
    /// them; the recorder's `never_sent`, 0 in a container).
    #[serde(default)]
    pub never_sent: u64,
    /// Messages the bag holds (the bag's own summary, as the analysis read it).
    pub in_bag: u64,
    /// published - never_sent - in_bag, as the recorder counts it (`TopicSummary::missing`) but
    /// against the bag the analysis read.
    pub missing: u64,
}

/// The recording of a run, checked.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Completeness {
    /// `container` (the recorder as a component: in memory) or `dds` (a recorder process).
    pub recorder: String,
    pub published: u64,
    pub in_bag: u64,
    pub missing: u64,
    pub topics: Vec<TopicCompleteness>,
}

/// The recorder's summary file, as `coop_recorder::RecordSummary::to_json` writes it (the fields
/// the check needs).
#[derive(Debug, Deserialize)]
struct RecorderSummary {
    source: String,
    topics: Vec<RecorderTopic>,
}

#[derive(Debug, Deserialize)]
struct RecorderTopic {
    topic: String,
    #[serde(rename = "type")]
    type_name: String,
    published: u64,
    #[serde(default)]
    never_sent: u64,
    in_bag: u64,
}

impl Completeness {
    /// Reads the recorder's summary `file` and holds its counts against the bag's `topics`.
    /// Returns the check and a warning per topic that lacks messages or whose bag count
    /// disagrees with the recorder's.
    pub fn check(
        file: &Path,
        topics: &[TopicSummary],
    ) -> Result<(Completeness, Vec<String>), AnalysisError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| AnalysisError::io(file, "read the recorder summary", e))?;
        let s: RecorderSummary = serde_json::from_str(&text).map_err(|e| AnalysisError::Json {
            path: file.to_path_buf(),
            source: e,
        })?;
        let mut warnings = vec![];
        let mut out = vec![];
        for t in &s.topics {
            let in_bag = topics
                .iter()
                .find(|b| b.name == t.topic)
                .map_or(0, |b| b.count);
            if in_bag != t.in_bag {
                warnings.push(format!(
                    "{}: the recorder wrote {} messages, the bag holds {}",
                    t.topic, t.in_bag, in_bag
                ));
            }
            let missing = t
                .published
                .saturating_sub(t.never_sent)
                .saturating_sub(in_bag);
            if missing > 0 {
                warnings.push(format!(
                    "{}: {missing} of {} published messages are not in the bag",
                    t.topic, t.published
                ));
            }
            out.push(TopicCompleteness {
                topic: t.topic.clone(),
                type_name: t.type_name.clone(),
                published: t.published,
                never_sent: t.never_sent,
                in_bag,
                missing,
            });
        }
        let c = Completeness {
            recorder: s.source,
            published: out.iter().map(|t| t.published).sum(),
            in_bag: out.iter().map(|t| t.in_bag).sum(),
            missing: out.iter().map(|t| t.missing).sum(),
            topics: out,
        };
        Ok((c, warnings))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bag(name: &str, count: u64) -> TopicSummary {
        TopicSummary {
            name: name.into(),
            type_name: "std_msgs/msg/String".into(),
            count,
        }
    }

    #[test]
    fn counts_are_held_against_the_bag() {
        let dir = std::env::temp_dir().join(format!("coop_completeness_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("record_summary.json");
        std::fs::write(
            &f,
            r#"{"source": "container", "topics": [
                {"topic": "/a", "type": "std_msgs/msg/String", "published": 10, "in_bag": 10},
                {"topic": "/b", "type": "std_msgs/msg/String", "published": 7, "in_bag": 5}
            ]}"#,
        )
        .unwrap();
        let (c, w) = Completeness::check(&f, &[bag("/a", 10), bag("/b", 5)]).unwrap();
        assert_eq!((c.published, c.in_bag, c.missing), (17, 15, 2));
        assert_eq!(c.recorder, "container");
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("/b: 2 of 7"), "{w:?}");
        // a bag that holds fewer than the recorder says it wrote is named too
        let (c, w) = Completeness::check(&f, &[bag("/a", 9), bag("/b", 5)]).unwrap();
        assert_eq!(c.topics[0].missing, 1);
        assert!(
            w.iter().any(|w| w.contains("the recorder wrote 10")),
            "{w:?}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_or_malformed_summary_is_an_error_naming_the_file() {
        let e = Completeness::check(Path::new("/nonexistent/summary.json"), &[]).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/summary.json"), "{e}");
    }
}

//! The recorder's status publication (`coop_graph::recorder_status`): per recorded topic, whether
//! the bag holds it from every writer's first message. Published, latched, when it changes (a new
//! topic, a writer's first message), at most every [`MIN_INTERVAL`]; never per message.

use std::time::{Duration, Instant};

use coop_graph::recorder_status::Held;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use coop_msgs::std_msgs::Header;

/// The least time between two status messages.
pub const MIN_INTERVAL: Duration = Duration::from_millis(20);

/// The status publisher of one recorder.
pub struct StatusPublisher {
    publisher: ros2_client::Publisher<DiagnosticArray>,
    /// the recorder node's fully qualified name (the status's name)
    node: String,
    dirty: bool,
    sent: Option<Instant>,
}

impl StatusPublisher {
    pub fn new(publisher: ros2_client::Publisher<DiagnosticArray>, node: &str) -> StatusPublisher {
        StatusPublisher {
            publisher,
            node: node.to_string(),
            dirty: true,
            sent: None,
        }
    }

    /// Something the status shows changed.
    pub fn mark(&mut self) {
        self.dirty = true;
    }

    /// Publishes `topics` if something changed and [`MIN_INTERVAL`] has passed since the last one.
    pub fn publish_if_due<'a>(&mut self, topics: impl Iterator<Item = (&'a str, Held)>) {
        if !self.dirty || self.sent.is_some_and(|t| t.elapsed() < MIN_INTERVAL) {
            return;
        }
        let msg = status_message(&self.node, topics);
        // a failed status write is not a recording error: the next change publishes again
        if self.publisher.publish(msg).is_ok() {
            self.dirty = false;
        }
        self.sent = Some(Instant::now());
    }
}

/// The status message: level OK while nothing is missing, WARN once a topic misses messages.
pub fn status_message<'a>(
    node: &str,
    topics: impl Iterator<Item = (&'a str, Held)>,
) -> DiagnosticArray {
    let mut missing = 0;
    let values: Vec<KeyValue> = topics
        .map(|(topic, held)| {
            missing += usize::from(matches!(held, Held::Missing(_)));
            KeyValue {
                key: topic.to_string(),
                value: held.as_value(),
            }
        })
        .collect();
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    DiagnosticArray {
        header: Header {
            stamp: Time {
                sec: now.as_secs() as i32,
                nanosec: now.subsec_nanos(),
            },
            frame_id: String::new(),
        },
        status: vec![DiagnosticStatus {
            level: if missing == 0 {
                DiagnosticStatus::OK
            } else {
                DiagnosticStatus::WARN
            },
            name: node.to_string(),
            message: if missing == 0 {
                format!("{} topics, none missing a message", values.len())
            } else {
                format!("{missing} of {} topics miss messages", values.len())
            },
            hardware_id: String::new(),
            values,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_topic_missing_messages_makes_the_status_a_warning() {
        let ok = status_message(
            "/recorder",
            [("/a", Held::FromFirst), ("/b", Held::NoMessageYet)].into_iter(),
        );
        let s = &ok.status[0];
        assert_eq!(s.level, DiagnosticStatus::OK);
        assert_eq!(s.name, "/recorder");
        assert_eq!(s.values[0].key, "/a");
        assert_eq!(Held::parse(&s.values[1].value), Some(Held::NoMessageYet));
        let warn = status_message("/recorder", [("/a", Held::Missing(3))].into_iter());
        assert_eq!(warn.status[0].level, DiagnosticStatus::WARN);
        assert_eq!(warn.status[0].message, "1 of 1 topics miss messages");
    }
}

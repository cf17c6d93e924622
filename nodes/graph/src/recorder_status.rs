//! The recorder's status topic: what a recorder holds of each topic it records, so that a lockstep
//! team can wait for it before the hardware leaves step 0 (the supervisor's `recorder.node`).
//!
//! `<recorder node>/status` (`/recorder/status` for the default name), `diagnostic_msgs/msg/DiagnosticArray`,
//! latched, published when it changes: one status named after the recorder node, one `KeyValue` per
//! recorded topic whose value is a [`Held`] written by [`Held::as_value`].

/// The status topic of the recorder node `node` (its fully qualified name, `/recorder`).
pub fn status_topic(node: &str) -> String {
    format!("{}/status", node.trim_end_matches('/'))
}

/// What the recorder holds of one topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Held {
    /// Subscribed; no message taken yet.
    NoMessageYet,
    /// Every writer's messages from its first one (sequence number 1) on, none missing.
    FromFirst,
    /// This many messages are missing (before the recorder joined, or lost since).
    Missing(u64),
}

const NO_MESSAGE_YET: &str = "no message yet";
const FROM_FIRST: &str = "from the first message";
const MISSING_SUFFIX: &str = " missing";

impl Held {
    /// The `KeyValue` value.
    pub fn as_value(self) -> String {
        match self {
            Held::NoMessageYet => NO_MESSAGE_YET.into(),
            Held::FromFirst => FROM_FIRST.into(),
            Held::Missing(n) => format!("{n}{MISSING_SUFFIX}"),
        }
    }

    /// The inverse of [`Held::as_value`]; `None` for any other text.
    ///
    /// ```
    /// use coop_graph::recorder_status::Held;
    /// for h in [Held::NoMessageYet, Held::FromFirst, Held::Missing(12)] {
    ///     assert_eq!(Held::parse(&h.as_value()), Some(h));
    /// }
    /// assert_eq!(Held::parse("12"), None);
    /// ```
    pub fn parse(value: &str) -> Option<Held> {
        match value {
            NO_MESSAGE_YET => Some(Held::NoMessageYet),
            FROM_FIRST => Some(Held::FromFirst),
            v => v
                .strip_suffix(MISSING_SUFFIX)
                .and_then(|n| n.parse().ok())
                .map(Held::Missing),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_topic_follows_the_node_name() {
        assert_eq!(status_topic("/recorder"), "/recorder/status");
        assert_eq!(status_topic("/lab/bagger/"), "/lab/bagger/status");
    }
}

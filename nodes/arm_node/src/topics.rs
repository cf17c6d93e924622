//! The arm node's topic names: its own topics relative to its namespace, and the diagnostics topic.
//! The names themselves are `coop_graph`'s (`nodes/graph/src/topics.rs`).

/// Topic of the diagnostics (diagnostic_msgs/msg/DiagnosticArray, 1 Hz wall clock).
pub const DIAGNOSTICS: &str = coop_graph::topics::DIAGNOSTICS;

/// Relative name of a topic of this node's own namespace (`/{ns}/x` -> `x`), from `coop_graph`.
pub fn own_topic(f: fn(&str) -> String) -> String {
    f("").trim_start_matches('/').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_graph::topics;

    #[test]
    fn own_topics_are_relative_graph_names() {
        assert_eq!(own_topic(topics::joint_states), "joint_states");
        assert_eq!(own_topic(topics::joint_reference), "joint_reference");
        assert_eq!(own_topic(topics::ee_pose), "ee_pose");
        assert_eq!(own_topic(topics::wrench), "wrench");
    }
}

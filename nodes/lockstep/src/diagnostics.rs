//! The 1 Hz `diagnostic_msgs/msg/DiagnosticArray` of a stepped node (protocol: refused inputs are counted
//! per topic and reason and published on `/diagnostics` at 1 Hz): one status named after the node, a key
//! `dropped {topic} {reason}` per counter, `dropped total`, then the node's own keys.

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use coop_msgs::std_msgs::Header;

use crate::DropTable;

/// Key of the drops of (topic, reason) pairs beyond the table's capacity (listed only if any).
pub const OVERFLOW_KEY: &str = "dropped (other topic and reason pairs)";

/// OK; WARN once an input counted in the total was dropped; ERROR if `error`.
pub fn level(drops: &DropTable, error: bool) -> u8 {
    if error {
        DiagnosticStatus::ERROR
    } else if drops.total() > 0 {
        DiagnosticStatus::WARN
    } else {
        DiagnosticStatus::OK
    }
}

/// Level and message of a node that runs: "running", or WARN "running; inputs dropped".
pub fn running(drops: &DropTable) -> (u8, String) {
    match level(drops, false) {
        DiagnosticStatus::OK => (DiagnosticStatus::OK, "running".to_string()),
        l => (l, "running; inputs dropped".to_string()),
    }
}

/// The DiagnosticArray of node `node` at `stamp` (the stamp of its current step): status `level` with
/// `message`, the counters of `drops`, their total, then `extra` (key, value) in order.
pub fn diagnostic_array(
    node: &str,
    stamp: Time,
    level: u8,
    message: String,
    drops: &DropTable,
    extra: impl IntoIterator<Item = (String, String)>,
) -> DiagnosticArray {
    let mut values: Vec<KeyValue> = drops
        .entries()
        .map(|(t, r, n)| KeyValue {
            key: format!("dropped {t} {r}"),
            value: n.to_string(),
        })
        .collect();
    if drops.overflow() > 0 {
        values.push(KeyValue {
            key: OVERFLOW_KEY.into(),
            value: drops.overflow().to_string(),
        });
    }
    values.push(KeyValue {
        key: "dropped total".into(),
        value: drops.total().to_string(),
    });
    values.extend(
        extra
            .into_iter()
            .map(|(key, value)| KeyValue { key, value }),
    );
    DiagnosticArray {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        status: vec![DiagnosticStatus {
            level,
            name: node.to_string(),
            message,
            hardware_id: String::new(),
            values,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(d: &DiagnosticArray, k: &str) -> Option<String> {
        d.status[0]
            .values
            .iter()
            .find(|x| x.key == k)
            .map(|x| x.value.clone())
    }

    #[test]
    fn counters_per_topic_and_reason_reach_the_diagnostics() {
        let mut c = DropTable::with_capacity(4);
        c.count("/arm1/joint_reference", "non-finite");
        c.count("/arm1/joint_reference", "non-finite");
        c.count("/platform1/cmd_vel", "out-of-order");
        let (l, m) = running(&c);
        assert_eq!(
            (l, m.as_str()),
            (DiagnosticStatus::WARN, "running; inputs dropped")
        );
        let d = diagnostic_array(
            "/sim_bridge",
            Time { sec: 1, nanosec: 0 },
            l,
            m,
            &c,
            [("step".to_string(), "1000".to_string())],
        );
        let s = &d.status[0];
        assert_eq!(s.name, "/sim_bridge");
        assert_eq!(d.header.stamp, Time { sec: 1, nanosec: 0 });
        let keys: Vec<&str> = s.values.iter().map(|v| v.key.as_str()).collect();
        assert_eq!(
            keys,
            [
                "dropped /arm1/joint_reference non-finite",
                "dropped /platform1/cmd_vel out-of-order",
                "dropped total",
                "step"
            ]
        );
        assert_eq!(
            value(&d, "dropped /arm1/joint_reference non-finite").as_deref(),
            Some("2")
        );
        assert_eq!(value(&d, "dropped total").as_deref(), Some("3"));
        assert_eq!(value(&d, OVERFLOW_KEY), None);
    }

    #[test]
    fn levels() {
        let mut c = DropTable::with_capacity(2);
        let past = c.register_aside("t", "past step");
        c.add(past);
        assert_eq!(running(&c), (DiagnosticStatus::OK, "running".to_string()));
        assert_eq!(level(&c, true), DiagnosticStatus::ERROR);
        let bad = c.register("t", "non-finite");
        c.add(bad);
        assert_eq!(level(&c, false), DiagnosticStatus::WARN);
    }
}

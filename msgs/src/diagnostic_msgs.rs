//! `diagnostic_msgs`: fault and health reports (`/diagnostics`).

use crate::macros::ros_message;
use crate::std_msgs::Header;

ros_message! {
    /// `diagnostic_msgs/msg/KeyValue`.
    pub struct KeyValue ("diagnostic_msgs/msg/KeyValue",
        include_str!("../interfaces/diagnostic_msgs/msg/KeyValue.msg"), derive_default) {
        pub key: String = "string",
        pub value: String = "string",
    }
}

ros_message! {
    /// `diagnostic_msgs/msg/DiagnosticStatus`; `level` is one of the associated constants.
    pub struct DiagnosticStatus ("diagnostic_msgs/msg/DiagnosticStatus",
        include_str!("../interfaces/diagnostic_msgs/msg/DiagnosticStatus.msg"), derive_default) {
        pub level: u8 = "byte",
        pub name: String = "string",
        pub message: String = "string",
        pub hardware_id: String = "string",
        pub values: Vec<KeyValue> = "diagnostic_msgs/KeyValue[]",
    }
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
    /// `(name, value)` of the `.msg` constants, checked against the `.msg` text by the tests.
    pub const CONSTANTS: &'static [(&'static str, i64)] =
        &[("OK", 0), ("WARN", 1), ("ERROR", 2), ("STALE", 3)];
}

ros_message! {
    /// `diagnostic_msgs/msg/DiagnosticArray`.
    pub struct DiagnosticArray ("diagnostic_msgs/msg/DiagnosticArray",
        include_str!("../interfaces/diagnostic_msgs/msg/DiagnosticArray.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub status: Vec<DiagnosticStatus> = "diagnostic_msgs/DiagnosticStatus[]",
    }
}

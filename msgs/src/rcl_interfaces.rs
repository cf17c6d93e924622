//! `rcl_interfaces`: Log (the type of `/rosout`).

use crate::builtin_interfaces::Time;
use crate::macros::ros_message;

ros_message! {
    /// `rcl_interfaces/msg/Log`; `level` is one of the associated constants.
    pub struct Log ("rcl_interfaces/msg/Log",
        include_str!("../interfaces/rcl_interfaces/msg/Log.msg"), derive_default) {
        pub stamp: Time = "builtin_interfaces/Time",
        pub level: u8 = "uint8",
        pub name: String = "string",
        pub msg: String = "string",
        pub file: String = "string",
        pub function: String = "string",
        pub line: u32 = "uint32",
    }
}

impl Log {
    pub const DEBUG: u8 = 10;
    pub const INFO: u8 = 20;
    pub const WARN: u8 = 30;
    pub const ERROR: u8 = 40;
    pub const FATAL: u8 = 50;
    /// `(name, value)` of the `.msg` constants, checked against the `.msg` text by the tests.
    pub const CONSTANTS: &'static [(&'static str, i64)] = &[
        ("DEBUG", 10),
        ("INFO", 20),
        ("WARN", 30),
        ("ERROR", 40),
        ("FATAL", 50),
    ];
}

//! `std_msgs`: Header and String.

use crate::builtin_interfaces::Time;
use crate::macros::ros_message;

ros_message! {
    /// `std_msgs/msg/Header`: time stamp and coordinate frame of the data.
    pub struct Header ("std_msgs/msg/Header",
        include_str!("../interfaces/std_msgs/msg/Header.msg"), derive_default) {
        pub stamp: Time = "builtin_interfaces/Time",
        pub frame_id: std::string::String = "string",
    }
}

ros_message! {
    /// `std_msgs/msg/String`.
    pub struct String ("std_msgs/msg/String",
        include_str!("../interfaces/std_msgs/msg/String.msg"), derive_default) {
        pub data: std::string::String = "string",
    }
}

impl Header {
    /// A header with the given stamp and frame.
    pub fn new(stamp: Time, frame_id: impl Into<std::string::String>) -> Self {
        Self {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}

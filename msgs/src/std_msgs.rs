//! `std_msgs`: Header, String and ColorRGBA.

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

ros_message! {
    /// `std_msgs/msg/ColorRGBA`: red, green, blue and alpha, each in [0, 1].
    pub struct ColorRGBA ("std_msgs/msg/ColorRGBA",
        include_str!("../interfaces/std_msgs/msg/ColorRGBA.msg"), derive_default) {
        pub r: f32 = "float32",
        pub g: f32 = "float32",
        pub b: f32 = "float32",
        pub a: f32 = "float32",
    }
}

impl ColorRGBA {
    /// From components.
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Self { r, g, b, a }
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

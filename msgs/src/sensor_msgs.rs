//! `sensor_msgs`: JointState, CompressedImage (a Marker's texture).

use crate::macros::ros_message;
use crate::std_msgs::Header;

ros_message! {
    /// `sensor_msgs/msg/JointState`: per joint name, position (rad or m), velocity, effort.
    pub struct JointState ("sensor_msgs/msg/JointState",
        include_str!("../interfaces/sensor_msgs/msg/JointState.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub name: Vec<String> = "string[]",
        pub position: Vec<f64> = "float64[]",
        pub velocity: Vec<f64> = "float64[]",
        pub effort: Vec<f64> = "float64[]",
    }
}

ros_message! {
    /// `sensor_msgs/msg/CompressedImage`: an image in `format` (e.g. `png`), as `data` bytes.
    pub struct CompressedImage ("sensor_msgs/msg/CompressedImage",
        include_str!("../interfaces/sensor_msgs/msg/CompressedImage.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub format: String = "string",
        pub data: Vec<u8> = "uint8[]",
    }
}

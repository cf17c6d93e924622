//! `tf2_msgs`: TFMessage (from ros2/geometry2, not in common_interfaces: its Jazzy `.msg` text
//! is the single line vendored in `interfaces/tf2_msgs/msg/TFMessage.msg`; the tests check its
//! fields and RIHS01 hash against the `rosbags` Jazzy type store).

use crate::geometry_msgs::TransformStamped;
use crate::macros::ros_message;

ros_message! {
    /// `tf2_msgs/msg/TFMessage`, the type of `/tf` and `/tf_static`.
    pub struct TFMessage ("tf2_msgs/msg/TFMessage",
        include_str!("../interfaces/tf2_msgs/msg/TFMessage.msg"), derive_default) {
        pub transforms: Vec<TransformStamped> = "geometry_msgs/TransformStamped[]",
    }
}

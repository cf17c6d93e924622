//! `nav_msgs`: Odometry.

use crate::geometry_msgs::{PoseWithCovariance, TwistWithCovariance};
use crate::macros::ros_message;
use crate::std_msgs::Header;

ros_message! {
    /// `nav_msgs/msg/Odometry`: pose in `header.frame_id`, twist in `child_frame_id`.
    pub struct Odometry ("nav_msgs/msg/Odometry",
        include_str!("../interfaces/nav_msgs/msg/Odometry.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub child_frame_id: String = "string",
        pub pose: PoseWithCovariance = "geometry_msgs/PoseWithCovariance",
        pub twist: TwistWithCovariance = "geometry_msgs/TwistWithCovariance",
    }
}

//! `trajectory_msgs`: JointTrajectory and JointTrajectoryPoint.

use crate::builtin_interfaces::Duration;
use crate::macros::ros_message;
use crate::std_msgs::Header;

ros_message! {
    /// `trajectory_msgs/msg/JointTrajectory`.
    pub struct JointTrajectory ("trajectory_msgs/msg/JointTrajectory",
        include_str!("../interfaces/trajectory_msgs/msg/JointTrajectory.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub joint_names: Vec<String> = "string[]",
        pub points: Vec<JointTrajectoryPoint> = "trajectory_msgs/JointTrajectoryPoint[]",
    }
}

ros_message! {
    /// `trajectory_msgs/msg/JointTrajectoryPoint`.
    pub struct JointTrajectoryPoint ("trajectory_msgs/msg/JointTrajectoryPoint",
        include_str!("../interfaces/trajectory_msgs/msg/JointTrajectoryPoint.msg"), derive_default) {
        pub positions: Vec<f64> = "float64[]",
        pub velocities: Vec<f64> = "float64[]",
        pub accelerations: Vec<f64> = "float64[]",
        pub effort: Vec<f64> = "float64[]",
        pub time_from_start: Duration = "builtin_interfaces/Duration",
    }
}

//! `coop_msgs/msg/*`: this suite's own messages (texts in `msgs/msg/*.msg`).

use crate::geometry_msgs::{Point, Quaternion, Wrench};
use crate::macros::ros_message;
use crate::std_msgs::Header;

ros_message! {
    /// `coop_msgs/msg/InternalWrench`: one arm's internal wrench f_int,i (eq. 24), the
    /// motion-inducing part f_ext,i and the measured wrench, all in the object frame, reduced to
    /// the (estimated) grasp point rho_i.
    pub struct InternalWrench ("coop_msgs/msg/InternalWrench",
        include_str!("../msg/InternalWrench.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub arm_id: u32 = "uint32",
        pub arm_name: String = "string",
        pub grasp_point: Point = "geometry_msgs/Point",
        pub internal: Wrench = "geometry_msgs/Wrench",
        pub external: Wrench = "geometry_msgs/Wrench",
        pub measured: Wrench = "geometry_msgs/Wrench",
    }
}

ros_message! {
    /// `coop_msgs/msg/InternalWrenchArray`: all arms of one step.
    pub struct InternalWrenchArray ("coop_msgs/msg/InternalWrenchArray",
        include_str!("../msg/InternalWrenchArray.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub arms: Vec<InternalWrench> = "coop_msgs/InternalWrench[]",
    }
}

ros_message! {
    /// `coop_msgs/msg/GraspEstimate`: estimated grasp rho_i^o, eta_i^o of one arm.
    pub struct GraspEstimate ("coop_msgs/msg/GraspEstimate",
        include_str!("../msg/GraspEstimate.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub arm_id: u32 = "uint32",
        pub arm_name: String = "string",
        pub rho: Point = "geometry_msgs/Point",
        pub eta: Quaternion = "geometry_msgs/Quaternion",
        pub converged: bool = "bool",
        pub residual: f64 = "float64",
    }
}

ros_message! {
    /// `coop_msgs/msg/TeamStatus`: team state (associated constants) with per-arm flags.
    pub struct TeamStatus ("coop_msgs/msg/TeamStatus",
        include_str!("../msg/TeamStatus.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub state: u8 = "uint8",
        pub reason: String = "string",
        pub arm_names: Vec<String> = "string[]",
        pub arm_ready: Vec<bool> = "bool[]",
        pub arm_fault: Vec<bool> = "bool[]",
    }
}

impl TeamStatus {
    pub const WAITING: u8 = 0;
    pub const RUNNING: u8 = 1;
    pub const HOLDING: u8 = 2;
    pub const STOPPED: u8 = 3;
    /// `(name, value)` of the `.msg` constants, checked against the `.msg` text by the tests.
    pub const CONSTANTS: &'static [(&'static str, i64)] = &[
        ("WAITING", 0),
        ("RUNNING", 1),
        ("HOLDING", 2),
        ("STOPPED", 3),
    ];
}

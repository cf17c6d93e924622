//! `rosgraph_msgs`: Clock (the type of `/clock`).

use crate::builtin_interfaces::Time;
use crate::macros::ros_message;

ros_message! {
    /// `rosgraph_msgs/msg/Clock`.
    pub struct Clock ("rosgraph_msgs/msg/Clock",
        include_str!("../interfaces/rosgraph_msgs/msg/Clock.msg"), derive_default) {
        pub clock: Time = "builtin_interfaces/Time",
    }
}

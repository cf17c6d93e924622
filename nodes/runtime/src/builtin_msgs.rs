//! The message types the runtime itself uses.

pub use coop_msgs::rosgraph_msgs::Clock as ClockMsg;

pub(crate) fn clock_nanos(m: &ClockMsg) -> i64 {
    crate::clock::from_sec_nanosec(m.clock.sec, m.clock.nanosec)
}

//! Test helpers: the demo node as a child process (killed on drop), the rclpy peer script with a
//! deadline, unique ROS domains.

#![allow(dead_code)]

pub use coop_test_support::{python_peer, ros_env, Proc};
use std::process::Command;
use std::time::Duration;

/// A ROS domain of its own for each test (and each concurrent test process).
pub fn domain(test_index: u16) -> u16 {
    100 + ((std::process::id() as u16 % 12) * 10 + test_index) % 130
}

/// The demo node on `domain` with `args` (stderr collected as its log; killed with its process
/// group when dropped).
pub fn spawn_demo(domain: u16, args: &[&str]) -> Proc {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_coop_demo_node"));
    ros_env(&mut cmd, domain);
    cmd.args(args);
    Proc::builder(cmd).what("coop_demo_node").spawn()
}

/// Runs tests/python/runtime_peer.py with a deadline; returns its JSON answer.
pub fn peer(domain: u16, args: &[&str], timeout: Duration) -> serde_json::Value {
    python_peer(domain, "runtime_peer.py", args, timeout)
}

/// A Header whose stamp's seconds number the sample.
pub fn stamp(sec: i32) -> coop_msgs::std_msgs::Header {
    let mut h = coop_msgs::std_msgs::Header::default();
    h.stamp.sec = sec;
    h
}

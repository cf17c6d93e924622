//! The environment of a ROS 2 process a test starts: its own domain, DDS on this machine only.

use std::process::Command;

/// Sets `cmd`'s ROS environment: `ROS_DOMAIN_ID` = `domain`, discovery on localhost only, Fast DDS
/// for an rclpy peer, and no inherited `ROS_LOCALHOST_ONLY` (deprecated in Jazzy, it would override
/// the discovery range).
///
/// ```
/// let mut cmd = std::process::Command::new("true");
/// coop_test_support::ros_env(&mut cmd, 42);
/// let envs: Vec<_> = cmd.get_envs().collect();
/// assert!(envs.contains(&(std::ffi::OsStr::new("ROS_DOMAIN_ID"), Some(std::ffi::OsStr::new("42")))));
/// ```
pub fn ros_env(cmd: &mut Command, domain: u16) {
    cmd.env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .env_remove("ROS_LOCALHOST_ONLY")
        .env_remove("ROS_STATIC_PEERS");
}

//! coop_markers_node's integration tests: the node in a container driven step by step on sim time, its
//! wall-clock pacing, its configuration, and an independent reader (rclpy, Fast DDS) of its
//! /team/markers.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod common;
mod config;
mod rclpy_reader;
mod sim_time;
mod wall_clock;

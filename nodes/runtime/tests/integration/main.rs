//! coop_runtime's integration tests: containers, rclpy interoperability, link faults, parameters.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains. The DDS transport tests (`tests/dds_*.rs`) stay binaries of their own: they load the
//! loopback with thousands of samples and must not share the machine with other tests of this crate (a
//! reliable sample's repair timed out when they ran beside the rest).

mod common;
mod container;
mod interop_rclpy;
mod link_faults;
mod param_reply_size;
mod per_node_args;

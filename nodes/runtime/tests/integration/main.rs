//! coop_runtime's integration tests: containers, DDS transport, rclpy interoperability, link faults, parameters.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod common;
mod container;
mod dds_batching;
mod dds_fanout;
mod dds_local_reader_ack;
mod dds_many_participants;
mod dds_reliable_hop;
mod interop_rclpy;
mod link_faults;
mod param_reply_size;
mod per_node_args;

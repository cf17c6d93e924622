//! coop_msgs's integration tests: bags and message types.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod bag;
mod common;
mod types;

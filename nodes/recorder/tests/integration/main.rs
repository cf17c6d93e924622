//! coop_recorder's integration tests: the recorder node over DDS and the container component.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod common;
mod component;
mod publisher_counts;
mod record;

//! The system tests: the architecture's documents, faults, link faults, scenarios, whole-system runs.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod architecture;
mod common;
mod controlled_stop;
mod faults;
mod layouts;
mod link_faults;
mod recording;
mod scenarios;
mod stop_latency;
mod system;
mod tare;

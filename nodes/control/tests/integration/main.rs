//! coop_control's integration tests: the arm step, the Python reference, sag, the team options.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod arm_step;
mod common;
mod python_reference;
mod sag;
mod team_options;

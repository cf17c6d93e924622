//! coop_world's integration tests: external wrench, Pinocchio reference, the paper's world.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod external_wrench;
mod pinocchio_reference;
mod profiles;
mod world_paper;

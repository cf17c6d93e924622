//! coop_model's integration tests: closed-form kinematics and dynamics, Pinocchio cross-checks, properties, URDF errors, workspace, descriptions that render.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

mod analytic;
mod common;
mod descriptions;
mod errors;
mod pinocchio;
mod properties;
mod workspace;

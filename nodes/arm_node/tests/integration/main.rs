//! coop_arm_node's integration tests: lockstep against a simulated arm, live gains, the object impedance.
//!
//! One test binary for the files beside this one (one link and one copy of the shared code
//! instead of one per file; CI builds every test binary). Each file is a module and keeps its own
//! ROS domains.

#[path = "common/arm_sim.rs"]
mod arm_sim;
mod live_gains;
mod lockstep;
mod object_impedance;

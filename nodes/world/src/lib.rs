//! # coop_world: the simulated world of the cooperative mobile manipulation experiment
//!
//! A pure Rust (no ROS) simulation of the paper's section II model, the world the sim-bridge runs:
//! N 7-DoF arms on K omnidirectional platforms rigidly grasping one object.
//!
//! | module | what | paper |
//! | --- | --- | --- |
//! | [`object`] | rigid object, body-frame dynamics on SE(3) | (1)-(3) |
//! | [`grasp`] | grasp spring-damper between end effector and TRUE grasp frame | (4), II-A |
//! | [`sensor`] | wrist F/T sensor (convention: wrench on the ee by the object, sensor frame) | IV-A |
//! | [`jr3`] | the JR3 receiver's signal chain (hardware profile) | IV-A |
//! | [`imperfection`] | each hardware-profile model switchable to its ideal counterpart | |
//! | [`platform`] | omnidirectional platform with delay and lag, or with [`wheels`] | (30) |
//! | [`wheels`] | four steered and driven wheels (hardware profile) | IV-A |
//! | [`seating`] | true grasps around the ruler-measured ones (hardware profile) | IV-A |
//! | [`jaw`] | the closing jaws' pull on the true grasp: the "initial tension" (hardware profile) | IV-B |
//! | [`arm`] | joint dynamics (ABA) under computed torque + J^T f | (11)-(13) |
//! | [`uncertainty`] | estimated grasps, arm geometry, encoder offsets | (6)-(9), (15)-(17) |
//! | [`world`] | construction (IK, settling) and the 1 ms step | |
//! | [`disturbance`] | scheduled external wrenches on the object (pushes, loads) | |
//! | [`config`] | the world as data, [`WorldConfig::paper_team`] | IV |
//! | [`world_file`] | world files that extend others (a profile applied to any world) | |
//!
//! Conventions: SI units; twists and wrenches (linear; angular); quaternions in config files (w, x, y, z).
//! Frames: `world` (z up), platform frame = the robot's `base_link` (x forward, z up, origin on the floor),
//! `object` (principal axes, origin at the centre of mass), arm chains rooted at their platform's base_link.

pub mod arm;
pub mod config;
pub mod delay;
pub mod disturbance;
pub mod errors;
pub mod grasp;
pub mod ik;
pub mod imperfection;
pub mod jaw;
pub mod jr3;
pub mod object;
pub mod platform;
pub mod rng;
pub mod seating;
pub mod sensor;
pub mod uncertainty;
pub mod wheels;
pub mod world;
pub mod world_file;

pub use arm::JointReference;
pub use config::{ArmConfig, GraspConfig, JointGains, ObjectConfig, PlatformConfig, WorldConfig};
pub use disturbance::ExternalWrench;
pub use errors::WorldError;
pub use grasp::{GraspGeometry, GraspSpring};
pub use platform::PlatformDynamics;
pub use sensor::SensorConfig;
pub use uncertainty::{ArmUncertainty, GraspEstimate};
pub use world::World;

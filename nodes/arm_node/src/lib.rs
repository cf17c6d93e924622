//! # coop_arm_node: the controller of one arm (paper Fig. 5, one box per arm)
//!
//! Reads its joint states `q_i`, its wrist wrench (the wrench the object exerts **on** the end effector,
//! sensor frame at the sensor origin: exactly the load `h_i` that `coop_control::arm_step` expects, so no
//! sign change at the boundary), the object's desired twist (object frame, input of (5)) and its
//! platform's compensation (33); runs `coop_control::arm_step::arm_step` (impedance (28), (5), (33),
//! (34), CLIK (15)) once per step; publishes `joint_reference` (q_r, qdot_r, qddot_r) and `ee_pose`
//! (x_i, platform frame).
//!
//! Protocol (docs/lockstep_protocol.md): in `lockstep` step k is computed once when joint_states(k), wrench(k),
//! desired_twist(k) and ee_compensation(k-1) are all there (first step: zero compensation); a resend of
//! step k's inputs republishes the cached outputs; past steps are dropped, future ones buffered. `ee_pose(k)`
//! is FK of the measured `q(k)` and goes out as soon as joint_states(k) arrives. In `realtime` each
//! joint_states+wrench pair of one step is computed with the latest twist and compensation; when those are
//! older than `stale_timeout` (in step time) the arm holds its last reference (zero velocity) and says so.
//! Non-finite values, wrong lengths and unknown joint names are dropped, counted and reported.
//!
//! ```no_run
//! let c = coop_runtime::Container::from_env().unwrap();
//! let node = coop_arm_node::declare(c.node(coop_arm_node::DEFAULT_NAME)).build().unwrap();
//! coop_arm_node::ArmNode::new(node).unwrap().run().unwrap();
//! ```
//!
//! # Modules
//!
//! One concept per module; every module uses only the modules above it in this list (no cycle), and
//! the crate root's [`NodeError`]:
//!
//! | module | holds | uses |
//! |---|---|---|
//! | [`params`] | every ROS 2 parameter of the node (also the options'), their validation, the live-tunable set [`Tunables`] | - |
//! | [`kinematics`] | the `coop_control` kinematics of the URDF chain ([`ModelKinematics`]) | - |
//! | [`topics`] | the node's own topic names and the diagnostics topic | - |
//! | [`inputs`] | parsing and checking of joint states, wrenches and twists | `kinematics` |
//! | [`options`] | the issue-9 options: their validated configuration and per-step maths | `params` |
//! | [`options_runtime`] | the options' topics and the team input of each step | `options`, `params`, `topics` |
//! | [`protocol`] | lockstep/realtime step bookkeeping on `coop_lockstep`: input rings, which step to compute, past/duplicate/future inputs, the step grid, drop accounting | `inputs`, `kinematics`, `topics` |
//! | `outputs` | `joint_reference`, `ee_pose`, `sensor_offset`, `/diagnostics`, the cache for resends | `kinematics`, `topics` |
//! | `compute` | one step's computation (the wrench less the sensor tare's offset, `arm_step`, then the options' step) | `kinematics`, `options_runtime`, `protocol` |
//! | `tuning` | live parameter changes (the parameter thread, applying [`Tunables`]) | `kinematics`, `options_runtime`, `params` |
//! | [`node`] | [`ArmNode`]: the struct, its set-up and its turn (`coop_runtime::Spin`), the `~/tare` service ([`TARE_SERVICE`]) | all of the above |
//!
//! In short: `params <- options <- options_runtime <- {compute, tuning} <- node`, with
//! `kinematics <- inputs <- protocol <- compute` and `{kinematics, topics} <- outputs <- node`.

mod compute;
pub mod inputs;
pub mod kinematics;
pub mod node;
pub mod options;
pub mod options_runtime;
mod outputs;
pub mod params;
#[rustfmt::skip]
pub mod parameters_generated;
pub mod protocol;
pub mod topics;
mod tuning;

pub use kinematics::{ModelKinematics, ARM_DOF};
pub use node::{ArmNode, TARE_SERVICE};
pub use params::{declare, Tunables};

/// Default node name (`-r __node:=` renames it).
pub const DEFAULT_NAME: &str = "arm";

/// Start-up or run-time failure of the node (exit code 2 for configuration errors, 1 otherwise).
pub use coop_runtime::NodeError;

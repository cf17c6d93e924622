//! # coop_object_trajectory_node: the desired object motion x_obj,d(t) (paper section IV-B)
//!
//! On `/clock(t_k)` it publishes `/object/desired_pose` (world frame) and `/object/desired_twist` (the
//! object **body** twist, object frame: the input of (5)) for step k (if not yet sent) and for step k+1,
//! so the arms of step k+1 never wait on it. Until `/team/status` says RUNNING it holds the start pose
//! with zero twist; the header stamp of the first RUNNING status is the start time `t_s`, and
//! `desired(k) = trajectory(t_k - t_s)` for `t_k >= t_s`. After the end of the path it holds the last
//! pose with zero twist; on HOLDING / STOPPED after the start it makes a controlled stop
//! ([`coop_control::controlled_stop`]): the object decelerates along its path within
//! `stop.linear_deceleration` / `stop.angular_deceleration` to rest, then holds. Kinds: `figure_eight` (the paper's),
//! `line`, `waypoints` (`coop_control::trajectory`). Everything published is a function of the step and
//! `t_s` only (no wall clock).

pub mod node;
pub mod parameters;
#[rustfmt::skip]
pub mod parameters_generated;
pub mod schedule;
pub mod trajectory_params;

pub use node::ObjectTrajectoryNode;
pub use parameters::declare;
pub use schedule::{Desired, Schedule};
pub use trajectory_params::build_trajectory;

pub const DEFAULT_NAME: &str = "object_trajectory";

/// Start-up or run-time failure of the node (exit code 2 for configuration errors, 1 otherwise).
pub use coop_runtime::NodeError;

//! # coop_markers_node: the team, drawn
//!
//! One `visualization_msgs/MarkerArray` on `/team/markers`, which RViz, Foxglove and Lichtblick draw
//! without plug-ins and the bags record: the object frame's outline (the paper's 1.20 m x 0.80 m
//! aluminium frame, section IV), each arm's internal force f_int,i (24) of `/object/internal_wrench` as
//! an arrow from its grasp point rho_i (green at 0 N, yellow at half, red at `force_color_max`), the
//! desired (`/object/desired_pose`) and the actual (`/object/pose`) object paths, and the team status
//! (`/team/status`) as a text above the object.
//!
//! - [`markers`]: one builder per kind of marker (namespace, id, type, frame), [`color`] their colours,
//!   [`path`] a path's points (spacing, window) and [`scene`] the newest inputs (bad ones skipped and
//!   counted), all pure;
//! - [`node`]: the ROS node ([`MarkersNode`]), a sequence of non-blocking turns; in a container the
//!   component `markers`, started by `launch_scripts/team.sh --markers`.
//!
//! Parameters: `nodes/markers_node/parameters.yaml` (`period`, `object.size`, `force_scale`,
//! `force_color_max`, `path.*`, ...).

pub mod color;
pub mod markers;
pub mod node;
pub mod parameters;
#[rustfmt::skip]
pub mod parameters_generated;
pub mod path;
pub mod scene;

pub use node::MarkersNode;
pub use parameters::declare;

/// Default node name.
pub const DEFAULT_NAME: &str = "markers";

/// Start-up or run-time failure of the node (exit code 2 for configuration errors, 1 otherwise).
pub use coop_runtime::NodeError;

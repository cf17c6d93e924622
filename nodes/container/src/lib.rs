//! # coop_container: composition for the node suite
//!
//! ROS 2 composition for our nodes: one process (one DDS participant) runs any set of the
//! suite's components, each a thread and a full ROS node of its own (name, namespace,
//! parameters, parameter services), messages between them in memory, every topic still on
//! DDS for outside peers.
//!
//! - [`spec`]: the command line `coop_container [--rt auto|off] --node KIND --ros-args ... --
//!   --node KIND --ros-args ...` (each node's own `--ros-args` section, as `ros2 run` takes it).
//! - [`components`]: the registry of component kinds (`arm`, `base_coordinator`,
//!   `object_trajectory`, `sim_bridge`, `internal_wrench`, `supervisor`, `markers`, `recorder`).
//! - [`run`]: builds every node on one `Container`, runs each on its own thread (real-time
//!   priority for the 1 kHz path when allowed), stops all when one ends, exit code of the worst.
//!
//! Deployment shapes (one process per node, one container per robot, the whole team in one
//! container) are launch configuration: `launch_scripts/shape_team.sh --shape process|robot|team`.

pub mod components;
pub mod run;
pub mod spec;

pub use components::{Component, Failure, KINDS};
pub use run::{run_container, RunReport};
pub use spec::{ContainerSpec, ExecutorKind, NodeSpec, RtPolicy, SpecError};

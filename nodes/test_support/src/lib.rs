//! Test helpers shared by the suite's crates (dev-dependency only): the counting allocator, where
//! the repository and the reference venv are, a run's log directory and its logs for a failure message, a Python reference asked with JSON, the ROS
//! environment of a child process, a child process killed with its process group on drop, and (feature
//! `runtime`) a container on loopback.

pub mod alloc;
mod logs;
mod paths;
mod process;
mod python;
mod ros;
#[cfg(feature = "runtime")]
pub mod runtime;

pub use logs::{logs_text, run_dir};
pub use paths::{venv, venv_python, workspace_root};
pub use process::{Proc, Spawn};
pub use python::{python_json, python_peer};
pub use ros::ros_env;

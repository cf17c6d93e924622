//! Test helpers shared by the suite's crates (dev-dependency only): the counting allocator, where
//! the repository and the reference venv are, a Python reference asked with JSON, and the ROS
//! environment of a child process.

pub mod alloc;
mod paths;
mod python;
mod ros;

pub use paths::{venv, venv_python, workspace_root};
pub use python::python_json;
pub use ros::ros_env;

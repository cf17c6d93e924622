//! Errors of the sim bridge: configuration (exit code 2), runtime failures (exit code 1), a fault stop (3), a
//! refused realtime start (4).

use std::path::PathBuf;

/// Everything that can stop the bridge.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// A parameter value is unusable.
    #[error("parameter '{param}': {reason}")]
    Param { param: String, reason: String },
    /// The world file cannot be read or parsed.
    #[error("world file '{}': {reason}", file.display())]
    WorldFile { file: PathBuf, reason: String },
    /// The world cannot be built from its configuration.
    #[error("world: {0}")]
    World(#[source] coop_world::WorldError),
    /// A robot description cannot be read.
    #[error("robot description '{}': {reason}", file.display())]
    Urdf { file: PathBuf, reason: String },
    /// ROS plumbing.
    #[error(transparent)]
    Runtime(#[from] coop_runtime::RuntimeError),
    /// The simulation failed while running (diverged, bad reference).
    #[error("simulation failed at step {step}: {source}")]
    Step {
        step: u64,
        #[source]
        source: coop_world::WorldError,
    },
    /// The team was stopped by a fault (silent input, internal force limit) and not resumed.
    #[error("team stopped by a fault: {0}")]
    Fault(String),
    /// Realtime: no settling window had enough references on time (start_gate).
    #[error("{0}")]
    StartRefused(String),
    /// Summary or trace file cannot be written.
    #[error("cannot write '{}': {reason}", file.display())]
    Output { file: PathBuf, reason: String },
}

impl NodeError {
    /// Process exit code: 2 for bad configuration, 1 for a runtime failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            NodeError::Param { .. }
            | NodeError::WorldFile { .. }
            | NodeError::World(_)
            | NodeError::Urdf { .. } => 2,
            NodeError::Runtime(coop_runtime::RuntimeError::Param(_))
            | NodeError::Runtime(coop_runtime::RuntimeError::Args(_))
            | NodeError::Runtime(coop_runtime::RuntimeError::Name(_))
            | NodeError::Runtime(coop_runtime::RuntimeError::Env { .. }) => 2,
            NodeError::Fault(_) => 3,
            NodeError::StartRefused(_) => 4,
            _ => 1,
        }
    }
}

impl coop_runtime::ExitStatus for NodeError {
    fn exit_code(&self) -> u8 {
        NodeError::exit_code(self)
    }
}

//! A node binary's `main`, the one start-up and exit protocol of every node of the suite: the container
//! from the command line, the node declared and built, the node's start and its loop (at its SCHED_FIFO
//! priority in realtime, `COOP_RT`), the container closed (its last writes flushed, the published counts
//! reported), and the exit code: 0 when the loop ends (duration, SIGINT/SIGTERM), 2 for a bad command line
//! or configuration (the reason on stderr, naming the file or parameter), 1 for a runtime failure, and the
//! node error's own [`ExitStatus`] beyond (the sim bridge's 3 for a fault stop, 4 for a refused start).
//!
//! ```no_run
//! # fn declare(b: coop_runtime::NodeBuilder) -> coop_runtime::NodeBuilder { b }
//! # struct N;
//! # impl N { fn run(self) -> Result<(), coop_runtime::NodeError> { Ok(()) } }
//! fn main() -> std::process::ExitCode {
//!     coop_runtime::binary::node_main("my_node", "my_node", declare, None, |_node| Ok(N), N::run)
//! }
//! ```

use std::fmt::Display;
use std::process::ExitCode;
use std::time::Duration;

use crate::{Container, NodeBuilder, NodeError, NodeHandle, RuntimeError};

/// How long the container lingers at the end so that the node's last samples leave (the
/// publisher's final writes, the latched status).
pub const CLOSE_LINGER: Duration = Duration::from_millis(100);

/// The exit code a node error maps to (the one its binary exits with, and the container's for it).
pub trait ExitStatus {
    fn exit_code(&self) -> u8;
}

impl ExitStatus for NodeError {
    fn exit_code(&self) -> u8 {
        NodeError::exit_code(self)
    }
}

/// A container or node that could not be set up: 2 for a bad command line, name, parameter or
/// environment variable, 1 for a DDS, topic or I/O failure.
impl ExitStatus for RuntimeError {
    fn exit_code(&self) -> u8 {
        match self {
            RuntimeError::Dds(_) | RuntimeError::Topic { .. } | RuntimeError::Io(_) => 1,
            RuntimeError::Args(_)
            | RuntimeError::Name(_)
            | RuntimeError::Param(_)
            | RuntimeError::Env { .. }
            | RuntimeError::SecondRecorder => 2,
        }
    }
}

/// Runs a node binary: `declare` adds the node's parameters to its builder (default name `name`),
/// `start` makes the node from its handle, `run` is its loop; `rt_priority`: its SCHED_FIFO priority in
/// realtime mode (`coop_runtime::realtime::priority`), `None` for a node that needs none. `binary` names
/// the program in the messages on stderr.
pub fn node_main<N, E>(
    binary: &str,
    name: &str,
    declare: impl FnOnce(NodeBuilder) -> NodeBuilder,
    rt_priority: Option<i32>,
    start: impl FnOnce(NodeHandle) -> Result<N, E>,
    run: impl FnOnce(N) -> Result<(), E>,
) -> ExitCode
where
    E: Display + ExitStatus,
{
    let c = match Container::from_env() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{binary}: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    let node = match declare(c.node(name)).build() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("{binary}: {e}");
            c.close(CLOSE_LINGER);
            return ExitCode::from(e.exit_code());
        }
    };
    let rt = node.clone();
    let r = start(node).and_then(|n| {
        if let Some(p) = rt_priority {
            crate::realtime::apply_for_binary(&rt, p);
        }
        run(n)
    });
    c.close(CLOSE_LINGER);
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{binary}: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

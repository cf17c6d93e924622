//! `internal_wrench_node`: f_int per arm (24) live on /object/internal_wrench (see the crate docs).
//! Exit codes: 0 on SIGINT/SIGTERM, 2 on bad configuration, 1 on a runtime failure.

use std::process::ExitCode;

use coop_internal_wrench_node::{declare, InternalWrenchNode, NodeError, DEFAULT_NAME};
use coop_runtime::Container;

fn run() -> Result<(), NodeError> {
    let c = Container::from_env()?;
    let node = declare(c.node(DEFAULT_NAME)).build()?;
    InternalWrenchNode::new(node)?.run()
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("internal_wrench_node: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

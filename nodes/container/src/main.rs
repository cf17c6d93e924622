//! `coop_container`: several nodes of the suite in one process (see the crate docs).
//!
//! ```text
//! coop_container --node arm --ros-args -r __ns:=/arm1 --params-file P -- \
//!                --node arm --ros-args -r __ns:=/arm2 --params-file P -- \
//!                --node base_coordinator --ros-args -r __ns:=/platform1 --params-file P
//! ```
//! Exit code: 0 when every node ended cleanly, else the worst of the nodes (2 bad
//! configuration, 1 runtime failure); SIGINT/SIGTERM stop every node.

use std::process::ExitCode;

use coop_container::{run_container, ContainerSpec};
use coop_runtime::ContainerOptions;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") && !args.iter().any(|a| a == "--node") {
        println!("usage: coop_container [--rt auto|off|always|batch] [--ros-args GLOBAL... --] --node KIND [--ros-args ARGS...] [-- --node KIND ...]");
        println!("kinds: {}", coop_container::KINDS.join(", "));
        return ExitCode::SUCCESS;
    }
    let spec = match ContainerSpec::parse(&args) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    match run_container(&spec, ContainerOptions::for_binary()) {
        Ok(report) => {
            for (name, r) in &report.nodes {
                if let Err(f) = r {
                    eprintln!("coop_container: {name}: error: {}", f.message);
                }
            }
            ExitCode::from(report.exit_code())
        }
        Err(f) => {
            eprintln!("coop_container: error: {}", f.message);
            ExitCode::from(f.exit_code)
        }
    }
}

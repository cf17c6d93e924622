//! `sim_bridge_node`: the simulated world of the suite as a ROS 2 node (see the crate docs).
//!
//! `sim_bridge_node --ros-args --params-file params/paper_unbiased.yaml -p mode:=lockstep -p duration:=3.0`
//! Exit codes: 0 when the duration is reached or on SIGINT/SIGTERM, 2 on bad configuration (file, parameter,
//! reason on stderr), 1 on a runtime failure, 3 when a fault (silent node, internal force limit) stopped the
//! team and no /team/resume came within `fault_hold_time`.

use std::process::ExitCode;

use coop_runtime::Container;
use coop_sim_bridge_node::{declare, NodeError, SimBridge, DEFAULT_NAME};

fn run() -> Result<(), NodeError> {
    let c = Container::from_env()?;
    let node = declare(c.node(DEFAULT_NAME)).build()?;
    let bridge = SimBridge::new(node.clone())?;
    // SCHED_FIFO for the stepping loop in realtime mode (COOP_RT=auto|off|always)
    coop_runtime::realtime::apply_for_binary(&node, coop_runtime::realtime::priority::SIM);
    bridge.run()?;
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sim_bridge_node: error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

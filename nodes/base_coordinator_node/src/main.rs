//! `base_coordinator_node --ros-args -r __ns:=/platform1 --params-file params/base_coordinator.yaml`
use std::process::ExitCode;

fn main() -> ExitCode {
    let c = match coop_runtime::Container::from_env() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("base_coordinator_node: {e}");
            return ExitCode::from(2);
        }
    };
    let node =
        match coop_base_coordinator_node::declare(c.node(coop_base_coordinator_node::DEFAULT_NAME))
            .build()
        {
            Ok(n) => n,
            Err(e) => {
                eprintln!("base_coordinator_node: {e}");
                return ExitCode::from(2);
            }
        };
    let rt = node.clone();
    let r = coop_base_coordinator_node::BaseCoordinatorNode::new(node).and_then(|n| {
        // SCHED_FIFO for the loop in realtime mode (COOP_RT=auto|off|always)
        let prio = coop_runtime::realtime::priority::COORDINATION;
        coop_runtime::realtime::apply_for_binary(&rt, prio);
        n.run()
    });
    c.close(std::time::Duration::from_millis(100));
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("base_coordinator_node: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

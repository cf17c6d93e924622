//! `base_coordinator_node --ros-args -r __ns:=/platform1 --params-file params/base_coordinator.yaml`
//! (its loop at SCHED_FIFO in realtime mode, COOP_RT=auto|off|always; exit codes: coop_runtime::binary)
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "base_coordinator_node",
        coop_base_coordinator_node::DEFAULT_NAME,
        coop_base_coordinator_node::declare,
        Some(coop_runtime::realtime::priority::COORDINATION),
        coop_base_coordinator_node::BaseCoordinatorNode::new,
        coop_base_coordinator_node::BaseCoordinatorNode::run,
    )
}

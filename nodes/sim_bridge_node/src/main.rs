//! `sim_bridge_node`: the simulated world of the suite as a ROS 2 node (see the crate docs).
//!
//! `sim_bridge_node --ros-args --params-file params/paper_unbiased.yaml -p mode:=lockstep -p duration:=3.0`
//! Exit codes: 0 when the duration is reached or on SIGINT/SIGTERM, 2 on bad configuration (file, parameter,
//! reason on stderr), 1 on a runtime failure, 3 when a fault (silent node, internal force limit) stopped the
//! team and no /team/resume came within `fault_hold_time`, 4 when the start was refused (coop_runtime::binary).
//! Its stepping loop runs at SCHED_FIFO in realtime mode (COOP_RT=auto|off|always).
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "sim_bridge_node",
        coop_sim_bridge_node::DEFAULT_NAME,
        coop_sim_bridge_node::declare,
        Some(coop_runtime::realtime::priority::SIM),
        coop_sim_bridge_node::SimBridge::new,
        |bridge| bridge.run().map(|_summary| ()),
    )
}

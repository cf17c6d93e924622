//! `supervisor_node --ros-args --params-file params/supervisor.yaml -p team.arms:=[arm1, arm2]`
//! (SCHED_FIFO in realtime mode: its heartbeat is every coordinator's fail safe; exit codes:
//! coop_runtime::binary)
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "supervisor_node",
        coop_supervisor_node::DEFAULT_NAME,
        coop_supervisor_node::declare,
        Some(coop_runtime::realtime::priority::COORDINATION),
        coop_supervisor_node::Supervisor::new,
        coop_supervisor_node::Supervisor::run,
    )
}

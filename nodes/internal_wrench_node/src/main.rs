//! `internal_wrench_node`: f_int per arm (24) live on /object/internal_wrench (see the crate docs).
//! Exit codes: 0 on SIGINT/SIGTERM, 2 on bad configuration, 1 on a runtime failure (coop_runtime::binary).
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "internal_wrench_node",
        coop_internal_wrench_node::DEFAULT_NAME,
        coop_internal_wrench_node::declare,
        // SCHED_FIFO in realtime mode: the live internal wrench is the supervisor's force limit
        Some(coop_runtime::realtime::priority::COORDINATION),
        coop_internal_wrench_node::InternalWrenchNode::new,
        coop_internal_wrench_node::InternalWrenchNode::run,
    )
}

//! `object_trajectory_node --ros-args --params-file params/object_trajectory.yaml`
//! (SCHED_FIFO in realtime mode: every arm needs its desired twist each step; exit codes: coop_runtime::binary)
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "object_trajectory_node",
        coop_object_trajectory_node::DEFAULT_NAME,
        coop_object_trajectory_node::declare,
        Some(coop_runtime::realtime::priority::COORDINATION),
        coop_object_trajectory_node::ObjectTrajectoryNode::new,
        coop_object_trajectory_node::ObjectTrajectoryNode::run,
    )
}

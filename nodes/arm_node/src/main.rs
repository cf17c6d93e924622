//! `arm_node --ros-args -r __ns:=/arm1 --params-file params/arm.yaml -p urdf:=urdf/robot1.urdf ...`
//! (its loop at SCHED_FIFO in realtime mode, COOP_RT=auto|off|always; exit codes: coop_runtime::binary)
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "arm_node",
        coop_arm_node::DEFAULT_NAME,
        coop_arm_node::declare,
        Some(coop_runtime::realtime::priority::CONTROL),
        coop_arm_node::ArmNode::new,
        coop_arm_node::ArmNode::run,
    )
}

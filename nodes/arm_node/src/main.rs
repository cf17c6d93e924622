//! `arm_node --ros-args -r __ns:=/arm1 --params-file params/arm.yaml -p urdf:=urdf/robot1.urdf ...`
use std::process::ExitCode;

fn main() -> ExitCode {
    let c = match coop_runtime::Container::from_env() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("arm_node: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match coop_arm_node::declare(c.node(coop_arm_node::DEFAULT_NAME)).build() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("arm_node: {e}");
            return ExitCode::from(2);
        }
    };
    let rt = node.clone();
    let r = coop_arm_node::ArmNode::new(node).and_then(|n| {
        // SCHED_FIFO for the loop in realtime mode (COOP_RT=auto|off|always)
        coop_runtime::realtime::apply_for_binary(&rt, coop_runtime::realtime::priority::CONTROL);
        n.run()
    });
    c.close(std::time::Duration::from_millis(100));
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("arm_node: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

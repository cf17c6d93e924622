//! `markers_node --ros-args --params-file params/markers.yaml --params-file params/paper_unbiased.yaml`:
//! the team as a visualization_msgs/MarkerArray on /team/markers (see the crate docs).
//! Exit codes: 0 on SIGINT/SIGTERM, 2 on bad configuration, 1 on a runtime failure.

use std::process::ExitCode;

fn main() -> ExitCode {
    let c = match coop_runtime::Container::from_env() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("markers_node: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match coop_markers_node::declare(c.node(coop_markers_node::DEFAULT_NAME)).build() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("markers_node: {e}");
            return ExitCode::from(2);
        }
    };
    let r = coop_markers_node::MarkersNode::new(node).and_then(|n| n.run());
    c.close(std::time::Duration::from_millis(100));
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("markers_node: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

//! `markers_node --ros-args --params-file params/markers.yaml --params-file params/paper_unbiased.yaml`:
//! the team as a visualization_msgs/MarkerArray on /team/markers (see the crate docs).
//! Exit codes: 0 on SIGINT/SIGTERM, 2 on bad configuration, 1 on a runtime failure (coop_runtime::binary).
fn main() -> std::process::ExitCode {
    coop_runtime::binary::node_main(
        "markers_node",
        coop_markers_node::DEFAULT_NAME,
        coop_markers_node::declare,
        None,
        coop_markers_node::MarkersNode::new,
        coop_markers_node::MarkersNode::run,
    )
}

//! The markers node's configuration: the team's parameter file is taken (its wildcard section's
//! parameters of other nodes skipped, `use_sim_time` read), and an object outline that is not 2 sizes
//! > 0 is refused at start, naming the parameter. Containers on ROS domain 40 (no topic is published).

use coop_markers_node::{declare, MarkersNode, DEFAULT_NAME};
use coop_runtime::{NodeHandle, RosArgs};

const DOMAIN: u16 = 40;

fn build(c: &coop_runtime::Container, args: &[&str]) -> Result<NodeHandle, String> {
    let args = RosArgs::parse(args).unwrap();
    declare(c.node(DEFAULT_NAME))
        .with_args(args)
        .build()
        .map_err(|e| e.to_string())
}

#[test]
fn the_team_parameter_file_is_taken_and_a_bad_outline_refused() {
    let root = coop_test_support::workspace_root();
    let role = root.join("params/markers.yaml");
    let team = root.join("params/paper_unbiased.yaml");
    let c = coop_test_support::runtime::loopback_container(DOMAIN);
    let handle = build(
        &c,
        &[
            "--ros-args",
            "--params-file",
            role.to_str().unwrap(),
            "--params-file",
            team.to_str().unwrap(),
        ],
    )
    .expect("the role defaults and the paper's parameter file");
    assert!(
        handle.clock().is_sim(),
        "use_sim_time of the file's /** section"
    );
    MarkersNode::new(handle).expect("the markers node");
    drop(c);
    for bad in ["[1.2]", "[1.2, 0.0]", "[1.2, -0.8]", "[1.2, 0.8, 0.1]"] {
        let c = coop_test_support::runtime::loopback_container(DOMAIN);
        let e = build(&c, &["--ros-args", "-p", &format!("object.size:={bad}")])
            .err()
            .unwrap_or_else(|| panic!("object.size {bad} accepted"));
        assert!(e.contains("object.size"), "{bad}: {e}");
    }
}

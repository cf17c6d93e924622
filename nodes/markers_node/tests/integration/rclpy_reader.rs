//! An independent reader: rclpy with Fast DDS (`tests/python/markers_peer.py`, from the venv) receives
//! /team/markers from a running markers_node process and decodes it as visualization_msgs/MarkerArray.
//! The node's inputs come from a scripted team in this test's container (over DDS, loopback, ROS domain
//! 36). Checked in what rclpy decoded: the topic's type, 8 markers (outline, 4 arrows, 2 paths, status)
//! with their types, frames, the arrows' endpoints and colours, and the status text.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use coop_msgs::msg::TeamStatus;
use coop_msgs::visualization_msgs::Marker;
use coop_test_support::{python_peer, Proc};

use crate::common::{force, Team, RHO};

const DOMAIN: u16 = 36;

#[test]
fn rclpy_decodes_the_marker_array_of_a_running_markers_node() {
    let mut node = Proc::node(
        env!("CARGO_BIN_EXE_markers_node"),
        DOMAIN,
        &["--ros-args", "-p", "period:=0.05"],
    )
    .spawn();
    let c = coop_test_support::runtime::loopback_container(DOMAIN);
    let team = Team::new(&c);
    let stop = Arc::new(AtomicBool::new(false));
    let stopped = Arc::clone(&stop);
    // the team goes on until the reader is done: inputs every 20 ms, each pose 2 mm further (arm 4's
    // force changes, arms 1-3 keep theirs)
    let script = std::thread::spawn(move || {
        team.status
            .publish(Team::status_of(TeamStatus::HOLDING, "trajectory finished"))
            .unwrap();
        let mut k = 0;
        while !stopped.load(Ordering::Acquire) && k < 5000 {
            team.step(k);
            k += 1;
            std::thread::sleep(Duration::from_millis(20));
        }
        k
    });
    let r = python_peer(
        DOMAIN,
        "markers_peer.py",
        &["--min-markers", "8", "--timeout", "60"],
        Duration::from_secs(120),
    );
    stop.store(true, Ordering::Release);
    let steps = script.join().unwrap();
    assert!(node.alive(), "markers_node ended early: {}", node.log());
    node.stop();
    assert_eq!(
        r["ok"],
        true,
        "no full marker array reached rclpy in 60 s: {r:#}\n{}",
        node.log()
    );
    assert!(steps > 0);
    assert_eq!(
        r["topic_types"],
        serde_json::json!(["visualization_msgs/msg/MarkerArray"])
    );
    let m = r["markers"].as_array().unwrap();
    let kinds: Vec<(&str, i64, i64)> = m
        .iter()
        .map(|x| {
            (
                x["ns"].as_str().unwrap(),
                x["id"].as_i64().unwrap(),
                x["type"].as_i64().unwrap(),
            )
        })
        .collect();
    let (line_list, arrow, strip, text) = (
        Marker::LINE_LIST as i64,
        Marker::ARROW as i64,
        Marker::LINE_STRIP as i64,
        Marker::TEXT_VIEW_FACING as i64,
    );
    assert_eq!(
        kinds,
        [
            ("object", 0, line_list),
            ("internal_force", 1, arrow),
            ("internal_force", 2, arrow),
            ("internal_force", 3, arrow),
            ("internal_force", 4, arrow),
            ("desired_path", 0, strip),
            ("actual_path", 0, strip),
            ("status", 0, text),
        ]
    );
    for x in m {
        assert_eq!(x["action"], Marker::ADD);
        assert_eq!(x["orientation_w"], 1.0, "identity orientation");
        let frame = if x["ns"].as_str().unwrap().ends_with("_path") {
            "world"
        } else {
            "object"
        };
        assert_eq!(x["frame_id"], frame, "{x}");
        assert_eq!(x["frame_locked"], frame == "object", "{x}");
    }
    assert_eq!(m[0]["points"].as_array().unwrap().len(), 8);
    // arms 1-3 have constant forces: 0 N (green), 20 N (yellow), 50 N (red)
    for i in 0..3 {
        let pts = m[1 + i]["points"].as_array().unwrap();
        let f = force(i, 0);
        for c in 0..3 {
            let (from, to) = (pts[0][c].as_f64().unwrap(), pts[1][c].as_f64().unwrap());
            assert_eq!(from, RHO[i][c], "arm {}: from rho_i", i + 1);
            assert!(
                (to - (RHO[i][c] + 0.01 * f[c])).abs() < 1e-12,
                "arm {}: {pts:?}",
                i + 1
            );
        }
        let rgb: Vec<f64> = (0..3)
            .map(|c| m[1 + i]["color"][c].as_f64().unwrap())
            .collect();
        let want = [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]][i];
        assert_eq!(rgb, want, "arm {}", i + 1);
    }
    assert!(m[5]["points"].as_array().unwrap().len() >= 2);
    assert_eq!(m[7]["text"], "HOLDING: trajectory finished");
}

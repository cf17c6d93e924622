//! The node suite as real processes over DDS on loopback, started by launch_scripts/team.sh, one ROS domain
//! per test (160-199). Needs the five node binaries (`cargo build --release --bins`) and, for the rclpy peer,
//! the venv (COOP_VENV or <root>/.venv).

use crate::common;

use std::process::{Command, Stdio};
use std::time::Duration;

use coop_control::trajectory::{FigureEight, Trajectory};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use common::*;

/// Bound on the internal force of every arm (norm of the force part of f_int (24), raw per step): the
/// paper's figure eight at 0.078 m/s with these impedances gives a few newtons (sigma(f1) = 2.16 N in the
/// paper's experiment); 10 N is far above that and far below what a bias or a broken loop produces.
const INTERNAL_FORCE_BOUND: f64 = 10.0;
/// Bound on the 300 ms moving average of the same.
const INTERNAL_FORCE_BOUND_SMOOTHED: f64 = 5.0;
/// The object must follow the desired path within 1 cm.
const TRACKING_BOUND: f64 = 0.01;
/// Bound on the vertical deviation (the team holds the 3.2 kg object on impedances of 200 N/m).
const SAG_BOUND: f64 = 0.015;

fn lock() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Checks a finished lockstep run: clean stop at the duration, tracking of the figure eight, internal forces.
fn check_run(logs: &std::path::Path, duration: f64, n_arms: usize, start: [f64; 3]) -> f64 {
    let sim = read_json(&logs.join("sim_summary.json"));
    let ctx = || logs_text(logs);
    assert_eq!(sim["stop_reason"], "duration reached", "{}", ctx());
    let ts = sim["ts"].as_f64().unwrap();
    let ks = sim["start_step"].as_u64().unwrap();
    let steps = sim["steps"].as_u64().unwrap();
    assert_eq!(steps, ks + (duration / ts).round() as u64, "{}", ctx());
    assert_eq!(sim["bad_inputs"], 0);
    let t_s = ks as f64 * ts;
    let path = FigureEight::new(
        Isometry3::from_parts(
            Translation3::new(start[0], start[1], start[2]),
            UnitQuaternion::identity(),
        ),
        0.5,
        20.0,
        1.0,
    )
    .unwrap();
    let trace = read_trace(&logs.join("object_trace.csv"));
    assert!(
        trace.len() as u64 >= steps / 10,
        "trace has {} rows",
        trace.len()
    );
    let mut worst: f64 = 0.0;
    let mut sag: f64 = 0.0;
    for (k, t, p, _q) in &trace {
        let desired = path.sample((t - t_s).max(0.0)).pose.translation.vector;
        let d = Vector3::from(*p) - desired;
        // The path is planar: its x-y error within 1 cm; the height is the grasp springs' and impedances'
        // sag under the object's weight, bounded separately.
        let e = d.xy().norm();
        worst = worst.max(e);
        assert!(
            e < TRACKING_BOUND,
            "step {k} (t = {t:.3} s): object at {p:?}, desired {:?}: x-y error {e:.4} m > {TRACKING_BOUND} m",
            desired.as_slice()
        );
        sag = sag.max(d.z.abs());
        assert!(
            d.z.abs() < SAG_BOUND,
            "step {k}: object height {} m, desired {} m",
            p[2],
            desired.z
        );
    }
    // The object did move along the path (not a team holding still).
    let last = trace.last().unwrap();
    let moved = (Vector3::from(last.2) - Vector3::from(start)).norm();
    let expected =
        (path.sample(last.1 - t_s).pose.translation.vector - Vector3::from(start)).norm();
    assert!(
        expected > 0.05 && moved > 0.5 * expected,
        "moved {moved} m, path {expected} m"
    );
    let iw = read_json(&logs.join("internal_wrench_summary.json"));
    let arms = iw["arms"].as_array().unwrap();
    assert_eq!(arms.len(), n_arms);
    for a in arms {
        let raw = a["max_internal_force"].as_f64().unwrap();
        let smooth = a["max_internal_force_smoothed"].as_f64().unwrap();
        assert!(a["samples"].as_u64().unwrap() > steps / 2, "{a}");
        assert!(
            raw < INTERNAL_FORCE_BOUND,
            "{}: |f_int| reached {raw} N",
            a["arm"]
        );
        assert!(
            smooth < INTERNAL_FORCE_BOUND_SMOOTHED,
            "{}: smoothed |f_int| reached {smooth} N",
            a["arm"]
        );
    }
    eprintln!(
        "run of {duration} s: worst x-y tracking error {:.2} mm, largest height error {:.2} mm, lockstep speed {:.2} sim s / wall s, {} resends",
        worst * 1e3,
        sag * 1e3,
        sim["speed"].as_f64().unwrap(),
        sim["resends"]
    );
    worst
}

/// (1) The paper's team in lockstep for 3 s of the figure eight.
#[test]
fn paper_team_lockstep_follows_the_figure_eight() {
    let _g = lock();
    let logs = log_dir("paper3s");
    run_team_ok("params/paper_unbiased.yaml", "lockstep", 3.0, 161, &logs);
    check_run(&logs, 3.0, 4, [0.0, 0.0, 0.9]);
}

/// (2) Two lockstep runs give bit-identical results.
#[test]
fn lockstep_is_deterministic() {
    let _g = lock();
    let a = log_dir("det_a");
    let b = log_dir("det_b");
    run_team_ok("params/paper_unbiased.yaml", "lockstep", 0.5, 171, &a);
    run_team_ok("params/paper_unbiased.yaml", "lockstep", 0.5, 172, &b);
    let sa = read_json(&a.join("sim_summary.json"));
    let sb = read_json(&b.join("sim_summary.json"));
    for key in [
        "steps",
        "start_step",
        "final_object_pose",
        "final_platform_poses",
        "last_reference_hash",
        "last_reference_positions",
        "state_hash",
    ] {
        assert_eq!(sa[key], sb[key], "{key} differs between two lockstep runs");
    }
    // And the whole object trajectory, row by row.
    let ta = std::fs::read_to_string(a.join("object_trace.csv")).unwrap();
    let tb = std::fs::read_to_string(b.join("object_trace.csv")).unwrap();
    assert_eq!(ta, tb, "object traces differ");

    // The same run with samples lost past DDS's repair (link faults where each node takes the topic):
    // the platforms' cmd_vel and ee_compensation, which step k needs from step k-1, and the arms' ee_pose
    // they are computed from. The sim bridge's resend brings every one back (the coordinator resends
    // k-1 with k; an arm resent the step it waits for resends its last step's outputs), and the result
    // is the same.
    let c = log_dir("det_lossy");
    let mut g = team_with(
        "params/paper_unbiased.yaml",
        "lockstep",
        0.5,
        173,
        &c,
        &[
            (
                "COOP_LINK_FAULTS",
                "/platform*/cmd_vel:loss=0.005;/platform*/ee_compensation:loss=0.005;/arm*/ee_pose:loss=0.005",
            ),
            ("COOP_LINK_FAULTS_SEED", "3"),
        ],
        &[],
    );
    let status = g.wait(Duration::from_secs(300));
    assert!(status.success(), "lossy run: {status}\n{}", logs_text(&c));
    let sc = read_json(&c.join("sim_summary.json"));
    assert!(
        sc["resends"].as_u64().unwrap() > 1,
        "no loss was repaired by a resend: {:#}",
        sc["resends"]
    );
    for key in [
        "steps",
        "final_object_pose",
        "last_reference_hash",
        "state_hash",
    ] {
        assert_eq!(sa[key], sc[key], "{key} differs with lost samples");
    }
}

/// (3) A real rclpy peer sees the node graph and topic types and echoes a wrench and a joint reference.
#[test]
fn rclpy_peer_sees_graph_and_messages() {
    let _g = lock();
    let py = venv_python();
    let logs = log_dir("rclpy");
    let domain = 181;
    let mut team = team("params/paper_unbiased.yaml", "lockstep", 4.0, domain, &logs);
    let mut cmd = Command::new(py);
    cmd.arg(workspace_root().join("tests/python/system_peer.py"))
        .args([
            "--arms",
            "arm1,arm2,arm3,arm4",
            "--platforms",
            "platform1,platform2",
            "--timeout",
            "90",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    ros_env(&mut cmd, domain);
    let peer = cmd.spawn().expect("start the rclpy peer");
    let out = peer.wait_with_output().expect("rclpy peer");
    let status = team.wait(Duration::from_secs(300));
    let text = String::from_utf8_lossy(&out.stdout);
    let res: serde_json::Value = serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "peer output is not JSON ({e}): {text}\nstderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(
        res["ok"].as_bool().unwrap(),
        "peer saw: {res:#}\n{}",
        logs_text(&logs)
    );
    assert!(status.success(), "team.sh: {status}\n{}", logs_text(&logs));
    let nodes: Vec<(String, String)> = res["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            (
                x[0].as_str().unwrap().to_string(),
                x[1].as_str().unwrap().to_string(),
            )
        })
        .collect();
    for (n, ns) in [
        ("sim_bridge", "/"),
        ("object_trajectory", "/"),
        ("internal_wrench", "/"),
        ("arm", "/arm1"),
        ("arm", "/arm4"),
        ("base_coordinator", "/platform1"),
        ("base_coordinator", "/platform2"),
    ] {
        assert!(
            nodes.contains(&(n.to_string(), ns.to_string())),
            "{ns}/{n} missing from {nodes:?}"
        );
    }
    let topics: Vec<(String, String)> = res["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            (
                x[0].as_str().unwrap().to_string(),
                x[1][0].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let expect = [
        ("/clock", "rosgraph_msgs/msg/Clock"),
        ("/arm1/joint_states", "sensor_msgs/msg/JointState"),
        ("/arm1/wrench", "geometry_msgs/msg/WrenchStamped"),
        (
            "/arm3/joint_reference",
            "trajectory_msgs/msg/JointTrajectory",
        ),
        ("/platform2/odom", "nav_msgs/msg/Odometry"),
        ("/platform1/cmd_vel", "geometry_msgs/msg/TwistStamped"),
        ("/object/pose", "geometry_msgs/msg/PoseStamped"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/team/status", "coop_msgs/msg/TeamStatus"),
        (
            "/object/internal_wrench",
            "coop_msgs/msg/InternalWrenchArray",
        ),
        ("/robot1/robot_description", "std_msgs/msg/String"),
    ];
    for (t, ty) in expect {
        assert!(
            topics.contains(&(t.to_string(), ty.to_string())),
            "{t} [{ty}] missing from {topics:?}"
        );
    }
    for arm in ["arm1", "arm2", "arm3", "arm4"] {
        let w = &res["wrench"][arm];
        assert_eq!(w["frame_id"], format!("{arm}_ft_sensor"));
        let f: Vec<f64> = w["force"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        // Each gripper carries about a quarter of the 3.2 kg object.
        let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(norm > 3.0 && norm < 20.0, "{arm}: |f| = {norm} N");
        let r = &res["joint_reference"][arm];
        assert_eq!(r["joint_names"].as_array().unwrap().len(), 7, "{r}");
        let pts = r["points"].as_array().unwrap();
        assert_eq!(pts.len(), 1);
        for field in ["positions", "velocities", "accelerations"] {
            assert_eq!(
                pts[0][field].as_array().unwrap().len(),
                7,
                "{arm} {field}: {r}"
            );
        }
        assert_eq!(pts[0]["time_from_start"], serde_json::json!([0, 0]));
    }
}

/// (4) Team size is a file change: 2 arms on one platform.
#[test]
fn two_arm_team_runs() {
    let _g = lock();
    let logs = log_dir("two_arms");
    run_team_ok("params/team_2arms.yaml", "lockstep", 2.0, 191, &logs);
    check_run(&logs, 2.0, 2, [0.0, 0.0, 0.9]);
}

/// (5) Realtime without an internal wrench node (`team.sh --no-internal-wrench`; the default shape in
/// realtime, one container): the start gate passes, the supervisor waits for the live internal wrench that
/// arms its force limit, and after `INTERNAL_WRENCH_WAIT` (1 s) starts the team without it, saying so; the
/// run then goes to its end.
#[test]
fn realtime_without_an_internal_wrench_starts_after_the_wait_and_says_so() {
    let _g = lock();
    let logs = log_dir("no_internal_wrench");
    let mut g = team_with(
        "params/team_2arms.yaml",
        "realtime",
        1.0,
        165,
        &logs,
        &[],
        // about the wait for the internal wrench, not the start gate (a loaded CI machine may not reach
        // 90 % on time)
        &[
            "--no-internal-wrench",
            "--supervisor-param",
            "start_min_on_time_share:=0.0",
        ],
    );
    let status = g.wait(Duration::from_secs(120));
    assert!(status.success(), "team.sh: {status}\n{}", logs_text(&logs));
    // the team shape's container logs every node to team.log
    let text = std::fs::read_to_string(logs.join("team.log")).unwrap_or_default();
    assert!(
        text.contains(
            "no /object/internal_wrench within 1.0 s of the start gate: the team starts without the internal-force limit"
        ),
        "{text}"
    );
    let sum = read_json(&logs.join("sim_summary.json"));
    assert_eq!(sum["stop_reason"], "duration reached", "{text}");
    let sup = read_json(&logs.join("supervisor_summary.json"));
    assert_eq!(sup["internal_wrench_heard"], false, "{sup:#}");
}

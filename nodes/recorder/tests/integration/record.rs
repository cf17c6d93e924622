//! recorder_node as a real process over DDS on loopback (each test on its own ROS domain in
//! 200..=229): round trips with a coop_runtime publisher and with rclpy (Fast DDS), signals,
//! output errors. Bags are read back by the Python `mcap` + `mcap-ros2-support` and `rosbags`
//! readers (tests/python/recorder_check.py).

use crate::common;

use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::*;
use coop_msgs::builtin_interfaces::{Duration as RosDuration, Time};
use coop_msgs::geometry_msgs::{TransformStamped, Vector3, Wrench, WrenchStamped};
use coop_msgs::msg::TeamStatus;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::std_msgs::{Header, String as RosString};
use coop_msgs::tf2_msgs::TFMessage;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::qos;
use serde_json::{json, Value};

const SUBSCRIBE_TIMEOUT: Duration = Duration::from_secs(30);
const EXIT_TIMEOUT: Duration = Duration::from_secs(20);

fn stamp(k: u32) -> Header {
    Header {
        stamp: Time {
            sec: (k / 1000) as i32,
            nanosec: (k % 1000) * 1_000_000,
        },
        frame_id: "arm1_ft_sensor".into(),
    }
}

fn wrench(k: u32) -> WrenchStamped {
    let f = f64::from(k);
    WrenchStamped {
        header: stamp(k),
        wrench: Wrench {
            force: Vector3 {
                x: 0.5 * f,
                y: -1.0 / (f + 3.0),
                z: 9.81,
            },
            torque: Vector3 {
                x: f * 1e-3,
                y: 0.0,
                z: -f,
            },
        },
    }
}

fn joint_reference(k: u32) -> JointTrajectory {
    let f = f64::from(k);
    JointTrajectory {
        header: stamp(k),
        joint_names: (1..=7).map(|j| format!("arm1_joint_{j}")).collect(),
        points: vec![JointTrajectoryPoint {
            positions: (0..7).map(|j| 0.1 * f64::from(j) + 1e-4 * f).collect(),
            velocities: (0..7).map(|j| -0.01 * f64::from(j)).collect(),
            accelerations: vec![0.25; 7],
            effort: vec![],
            time_from_start: RosDuration { sec: 0, nanosec: 0 },
        }],
    }
}

fn tf(k: u32) -> TFMessage {
    let mut t = TransformStamped {
        header: stamp(k),
        child_frame_id: "platform1".into(),
        ..Default::default()
    };
    t.header.frame_id = "world".into();
    t.transform.translation.x = 1e-3 * f64::from(k);
    t.transform.rotation.w = 1.0;
    TFMessage {
        transforms: vec![t.clone(), t],
    }
}

fn team_status() -> TeamStatus {
    TeamStatus {
        header: stamp(20),
        state: TeamStatus::RUNNING,
        reason: "started by the test".into(),
        arm_names: vec!["arm1".into(), "arm2".into()],
        arm_ready: vec![true, true],
        arm_fault: vec![false, false],
    }
}

/// Round trip with a coop_runtime container: several topics and types, a latched topic
/// published before the recorder starts, a best-effort topic, a requested topic that never
/// appears; then SIGTERM, exit 0, and every message decoded by both readers.
#[test]
fn round_trip_with_coop_runtime_publishers() {
    let domain = 201;
    let c = loopback_container(domain);
    let node = c.node("rs_pub").build().unwrap();
    let status = node
        .publisher::<TeamStatus>("/team/status", qos::latched())
        .unwrap();
    let st = team_status();
    status.publish(st.clone()).unwrap();
    let w_pub = node
        .publisher::<WrenchStamped>("/arm1/wrench", qos::reliable_state())
        .unwrap();
    let j_pub = node
        .publisher::<JointTrajectory>("/arm1/joint_reference", qos::reliable_state())
        .unwrap();
    let tf_pub = node
        .publisher::<TFMessage>("/tf", qos::reliable_state())
        .unwrap();
    let clock_pub = node.publisher::<Clock>("/clock", qos::clock()).unwrap();

    let bag = bag_path("coop_round_trip");
    let out = format!("output:={}", bag.display());
    let summary_file = bag.with_extension("summary.json");
    let summary_arg = format!("summary_file:={}", summary_file.display());
    let mut rec = recorder(
        domain,
        &[
            "--ros-args",
            "-p",
            &out,
            "-p",
            &summary_arg,
            "-p",
            "topics:=[/team/status, /arm1/wrench, arm1/joint_reference, /tf, /clock, /never/published]",
        ],
    );
    assert!(
        rec.wait_for_logs(
            &[
                "subscribed to /team/status [coop_msgs/msg/TeamStatus] (reliable, transient local",
                "subscribed to /arm1/wrench [geometry_msgs/msg/WrenchStamped] (reliable, transient local",
                "subscribed to /arm1/joint_reference",
                "subscribed to /tf [tf2_msgs/msg/TFMessage]",
                "subscribed to /clock [rosgraph_msgs/msg/Clock] (best effort",
            ],
            SUBSCRIBE_TIMEOUT
        ),
        "recorder did not subscribe:\n{}",
        rec.log()
    );
    // let the writers learn about the new readers (SEDP) before publishing
    std::thread::sleep(Duration::from_secs(3));
    let n = 300u32;
    let (mut ws, mut js, mut tfs, mut clocks) = (vec![], vec![], vec![], vec![]);
    for k in 0..n {
        let (w, j, t) = (wrench(k), joint_reference(k), tf(k));
        let cl = Clock {
            clock: stamp(k).stamp,
        };
        w_pub.publish(w.clone()).unwrap();
        j_pub.publish(j.clone()).unwrap();
        tf_pub.publish(t.clone()).unwrap();
        clock_pub.publish(cl.clone()).unwrap();
        ws.push(w);
        js.push(j);
        tfs.push(t);
        clocks.push(cl);
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(1500));
    rec.signal("-TERM");
    let code = rec.wait_exit(EXIT_TIMEOUT);
    let log = rec.log();
    assert_eq!(code.and_then(|s| s.code()), Some(0), "exit: {log}");
    assert!(
        log.contains(&format!(
            "/arm1/wrench [geometry_msgs/msg/WrenchStamped]: {n} messages of {n} published (counted by the sequence numbers; 0 never sent), 0 missing ({n} received"
        )) && log.contains("0 errors, 0 missed; reader reliable, transient local"),
        "per-topic counts at the end: {log}"
    );
    // the same counts in the summary file (publishers counted by their DDS sequence numbers) and
    // in metadata.yaml's custom_data
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_file).unwrap()).unwrap();
    assert_eq!(summary["source"], "dds");
    let topic = |name: &str| {
        summary["topics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["topic"] == name)
            .cloned()
            .unwrap_or_else(|| panic!("{name} not in {summary}"))
    };
    for name in ["/arm1/wrench", "/arm1/joint_reference", "/tf"] {
        let t = topic(name);
        assert_eq!(
            (&t["published"], &t["in_bag"], &t["missing"]),
            (&json!(n), &json!(n), &json!(0)),
            "{t}"
        );
    }
    assert_eq!(topic("/team/status")["published"], json!(1));
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(
        meta.contains("published:/arm1/wrench") && meta.contains("missing:/arm1/wrench"),
        "{meta}"
    );
    assert!(
        log.contains("/never/published: no publisher appeared"),
        "{log}"
    );
    let expected = json!({
        "topics": {
            "/team/status": topic_spec(&[st], "exact", "reliable", "transient_local"),
            "/arm1/wrench": topic_spec(&ws, "exact", "reliable", "transient_local"),
            "/arm1/joint_reference": topic_spec(&js, "exact", "reliable", "transient_local"),
            "/tf": topic_spec(&tfs, "exact", "reliable", "transient_local"),
            "/clock": topic_spec(&clocks, "subset", "best_effort", "volatile"),
        },
        "absent": ["/never/published"],
    });
    let res = check_bag("full", &bag, &expected);
    assert_ok(&res, &log);
    assert_eq!(res["metadata_version"], json!(9));
    // log time = receive time, publish time = the DDS source timestamp (same host clock)
    let lag = res["log_minus_publish_ms"].as_array().unwrap();
    let (lo, hi) = (lag[0].as_f64().unwrap(), lag[1].as_f64().unwrap());
    assert!(
        (0.0..10_000.0).contains(&lo) && hi < 10_000.0,
        "lag {lo}..{hi} ms"
    );
    c.close(Duration::from_millis(100));
}

/// Round trip with rclpy (Fast DDS) publishers and two recorders at once: the short command
/// line without `msg_paths` skips (and reports) the type coop_msgs does not define; the one
/// with `msg_paths` pointing at the venv's share directory records it too.
#[test]
fn round_trip_with_rclpy_publishers_and_unknown_type() {
    let domain = 202;
    let bag_a = bag_path("rclpy_known");
    let bag_b = bag_path("rclpy_msg_paths");
    let mut rec_a = recorder(domain, &["-o", bag_a.to_str().unwrap(), "-e", "/py/.*"]);
    let share = venv().join("share");
    let paths = format!("msg_paths:=[{}]", share.display());
    let out_b = format!("output:={}", bag_b.display());
    let mut rec_b = recorder(
        domain,
        &[
            "--ros-args",
            "-p",
            &out_b,
            "-p",
            "regex:=/py/.*",
            "-p",
            &paths,
        ],
    );
    // the same through AMENT_PREFIX_PATH (as rosbag2 finds definitions)
    let bag_c = bag_path("rclpy_ament");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_recorder_node"));
    ros_env(&mut cmd, domain);
    cmd.env(
        "AMENT_PREFIX_PATH",
        format!("/nonexistent:{}", venv().display()),
    )
    .args(["-o", bag_c.to_str().unwrap(), "-e", "/py/.*"]);
    let mut rec_c = spawn(cmd);
    let script = workspace_root().join("tests/python/recorder_rclpy_pub.py");
    let mut cmd = Command::new(venv_python());
    ros_env(&mut cmd, domain);
    // every recorder must have matched (a skips /py/int)
    cmd.arg(&script)
        .args(["--count", "100", "--timeout", "40"])
        .args([
            "--wait-for",
            "/py/latched=3,/py/wrench=3,/py/joints=3,/py/odom=3,/py/int=2",
        ]);
    let mut py = spawn(cmd);
    let st = py.wait_exit(Duration::from_secs(90));
    let out = py.stdout_text();
    assert!(
        st.is_some_and(|s| s.success()),
        "rclpy publisher failed: {}\nrecorder a:\n{}\nrecorder b:\n{}",
        py.log(),
        rec_a.log(),
        rec_b.log()
    );
    let published: Value = serde_json::from_str(&out).expect("publisher JSON");
    assert_eq!(
        published["ok"],
        json!(true),
        "the recorders never subscribed to every topic:\n{}\n{}",
        rec_a.log(),
        rec_b.log()
    );
    let p = &published["published"];
    for r in [&rec_a, &rec_b, &rec_c] {
        r.signal("-INT");
    }
    let code_a = rec_a.wait_exit(EXIT_TIMEOUT);
    let code_b = rec_b.wait_exit(EXIT_TIMEOUT);
    let code_c = rec_c.wait_exit(EXIT_TIMEOUT);
    let (log_a, log_b, log_c) = (rec_a.log(), rec_b.log(), rec_c.log());
    assert_eq!(code_a.and_then(|s| s.code()), Some(0), "{log_a}");
    assert_eq!(code_b.and_then(|s| s.code()), Some(0), "{log_b}");
    assert_eq!(code_c.and_then(|s| s.code()), Some(0), "{log_c}");
    assert!(
        log_a.contains("not recording /py/int [std_msgs/msg/Int32]: type std_msgs/msg/Int32 is not known to coop_msgs"),
        "{log_a}"
    );
    let spec = |topic: &str, ty: &str, durability: &str| {
        json!({"type": ty, "messages": p[topic], "match": "exact",
               "reliability": "reliable", "durability": durability})
    };
    let mut topics = json!({
        "/py/latched": spec("/py/latched", "std_msgs/msg/String", "transient_local"),
        "/py/wrench": spec("/py/wrench", "geometry_msgs/msg/WrenchStamped", "volatile"),
        "/py/joints": spec("/py/joints", "sensor_msgs/msg/JointState", "volatile"),
        "/py/odom": spec("/py/odom", "nav_msgs/msg/Odometry", "volatile"),
    });
    let res = check_bag(
        "full",
        &bag_a,
        &json!({"topics": topics, "absent": ["/py/int"]}),
    );
    assert_ok(&res, &log_a);
    topics["/py/int"] = spec("/py/int", "std_msgs/msg/Int32", "volatile");
    let res = check_bag("full", &bag_b, &json!({"topics": topics}));
    assert_ok(&res, &log_b);
    let res = check_bag("full", &bag_c, &json!({"topics": topics}));
    assert_ok(&res, &log_c);
    assert!(log_b.contains("definition from"), "{log_b}");
}

/// A publisher thread sending wrench(k) at about 1 kHz until `stop`; returns what it sent.
fn publish_until(
    publisher: coop_runtime::Publisher<WrenchStamped>,
    stop: Arc<AtomicBool>,
    max: u32,
) -> std::thread::JoinHandle<Vec<WrenchStamped>> {
    std::thread::spawn(move || {
        let mut sent = vec![];
        let t0 = Instant::now();
        for k in 0..max {
            if stop.load(Ordering::Acquire) {
                break;
            }
            let m = wrench(k);
            publisher.publish(m.clone()).unwrap();
            sent.push(m);
            let next = t0 + Duration::from_micros(1000 * u64::from(k + 1));
            if let Some(d) = next.checked_duration_since(Instant::now()) {
                std::thread::sleep(d);
            }
        }
        sent
    })
}

fn wait_subscribed(rec: &mut Proc, topic: &str) {
    assert!(
        rec.wait_for_log(&format!("subscribed to {topic}"), SUBSCRIBE_TIMEOUT),
        "recorder did not subscribe to {topic}:\n{}",
        rec.log()
    );
    // let the publisher learn about the new reader (SEDP) before it publishes
    std::thread::sleep(Duration::from_secs(3));
}

/// SIGTERM while messages keep coming: exit 0, a complete bag (summary, metadata.yaml), and
/// what it holds is exactly the first n messages sent.
#[test]
fn sigterm_mid_run_leaves_a_valid_bag() {
    let domain = 204;
    let c = loopback_container(domain);
    let node = c.node("rs_pub").build().unwrap();
    let publisher = node
        .publisher::<WrenchStamped>("/arm2/wrench", qos::reliable_state())
        .unwrap();
    let bag = bag_path("sigterm");
    let mut rec = recorder(domain, &["-o", bag.to_str().unwrap(), "/arm2/wrench"]);
    wait_subscribed(&mut rec, "/arm2/wrench");
    let stop = Arc::new(AtomicBool::new(false));
    let h = publish_until(publisher, Arc::clone(&stop), 60_000);
    std::thread::sleep(Duration::from_millis(2500));
    rec.signal("-TERM");
    let code = rec.wait_exit(EXIT_TIMEOUT);
    stop.store(true, Ordering::Release);
    let sent = h.join().unwrap();
    let log = rec.log();
    assert_eq!(code.and_then(|s| s.code()), Some(0), "{log}");
    let res = check_bag(
        "full",
        &bag,
        &json!({"topics": {"/arm2/wrench": topic_spec(&sent, "prefix", "reliable", "transient_local")}}),
    );
    assert_ok(&res, &log);
    let n = res["counts"]["/arm2/wrench"].as_u64().unwrap();
    assert!(n >= 1000, "only {n} messages in 2.5 s at 1 kHz: {log}");
    assert!(
        log.contains(&format!(
            "/arm2/wrench [geometry_msgs/msg/WrenchStamped]: {n} messages"
        )),
        "the final report matches the bag ({n}): {log}"
    );
    c.close(Duration::from_millis(100));
}

/// SIGKILL: no summary, no metadata.yaml, but every chunk written before is readable; the
/// writer flushes at least every second even when no message arrives, so a kill 2.5 s after
/// the last message loses nothing.
#[test]
fn sigkill_leaves_flushed_chunks_readable() {
    let domain = 205;
    let c = loopback_container(domain);
    let node = c.node("rs_pub").build().unwrap();
    let publisher = node
        .publisher::<WrenchStamped>("/arm3/wrench", qos::reliable_state())
        .unwrap();
    let bag = bag_path("sigkill");
    let mut rec = recorder(domain, &["-o", bag.to_str().unwrap(), "/arm3/wrench"]);
    wait_subscribed(&mut rec, "/arm3/wrench");
    let sent = publish_until(publisher, Arc::new(AtomicBool::new(false)), 1500)
        .join()
        .unwrap();
    let file = bag.join(format!(
        "{}_0.mcap",
        bag.file_name().unwrap().to_str().unwrap()
    ));
    let want = json!({"topics": {"/arm3/wrench": topic_spec(&sent, "exact", "reliable", "transient_local")}});
    // kill once the flushed chunks hold every message (the flush interval is 1 s; a loaded
    // machine may take longer to deliver and flush them: wait for it, not for a fixed time)
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        std::thread::sleep(Duration::from_millis(1000));
        if file.exists() && check_bag("stream", &file, &want)["ok"] == Value::Bool(true) {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the recorder did not flush all {} messages within 60 s",
            sent.len()
        );
    }
    rec.signal("-KILL");
    let code = rec.wait_exit(EXIT_TIMEOUT);
    let log = rec.log();
    assert!(code.is_some_and(|s| s.code().is_none()), "killed: {code:?}");
    assert!(!bag.join("metadata.yaml").exists());
    let res = check_bag("stream", &file, &want);
    assert_ok(&res, &log);
    assert!(
        res["stream_error"].is_string(),
        "a killed recorder leaves no footer: {res}"
    );
    c.close(Duration::from_millis(100));
}

/// Unwritable or unusable output paths and a missing selection: a message naming the path
/// (or parameter), non-zero exit, at start.
#[test]
fn bad_output_is_a_clear_error_at_start() {
    let domain = 206;
    let cases: Vec<(Vec<String>, String)> = {
        let busy = bag_path("not_empty");
        std::fs::create_dir_all(&busy).unwrap();
        std::fs::write(busy.join("something"), b"x").unwrap();
        let file = bag_path("a_file");
        std::fs::write(&file, b"x").unwrap();
        vec![
            (
                vec!["-o".into(), "/proc/coop_no_such/bag".into(), "-a".into()],
                "/proc/coop_no_such/bag".into(),
            ),
            (
                vec!["-o".into(), busy.display().to_string(), "-a".into()],
                busy.display().to_string(),
            ),
            (
                vec![
                    "-o".into(),
                    file.join("bag").display().to_string(),
                    "-a".into(),
                ],
                file.join("bag").display().to_string(),
            ),
        ]
    };
    for (args, path) in cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let mut rec = recorder(domain, &a);
        let code = rec.wait_exit(EXIT_TIMEOUT);
        let log = rec.log();
        let code = code.and_then(|s| s.code());
        assert!(
            code.is_some_and(|c| c != 0),
            "{args:?}: exit {code:?}: {log}"
        );
        assert!(
            log.contains("recorder_node: error: bag") && log.contains(&path),
            "{args:?}: the message names {path}: {log}"
        );
    }
    let mut rec = recorder(domain, &[]);
    let code = rec.wait_exit(EXIT_TIMEOUT).and_then(|s| s.code());
    let log = rec.log();
    assert_eq!(code, Some(2), "{log}");
    assert!(log.contains("nothing to record"), "{log}");
}

/// A write that fails mid-run (the file size limit stands in for a full disk: the same
/// EFBIG/ENOSPC path through the writer): the recorder stops with a message naming the file
/// and a non-zero exit, never silently.
#[test]
fn failing_write_stops_with_an_error_naming_the_file() {
    let domain = 207;
    let c = loopback_container(domain);
    let node = c.node("rs_pub").build().unwrap();
    let publisher = node
        .publisher::<RosString>("/big", qos::reliable_state())
        .unwrap();
    let bag = bag_path("efbig");
    // RLIMIT_FSIZE of 64 KiB with SIGXFSZ ignored: writes beyond it fail with EFBIG
    let mut cmd = Command::new("bash");
    ros_env(&mut cmd, domain);
    cmd.args([
        "-c",
        "trap '' XFSZ; ulimit -f 64; exec \"$0\" \"$@\"",
        env!("CARGO_BIN_EXE_recorder_node"),
        "-o",
        bag.to_str().unwrap(),
        "--ros-args",
        "-p",
        "topics:=[/big]",
        "-p",
        "compression:=none",
        "-p",
        "flush_interval:=0.1",
    ]);
    let mut rec = spawn(cmd);
    wait_subscribed(&mut rec, "/big");
    // incompressible-looking text, 8 KiB a message
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let t0 = Instant::now();
    let mut exited = None;
    while t0.elapsed() < Duration::from_secs(20) {
        let data: String = (0..8192)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                char::from(b'a' + (x % 26) as u8)
            })
            .collect();
        publisher.publish(RosString { data }).unwrap();
        std::thread::sleep(Duration::from_millis(5));
        if let Ok(Some(st)) = rec.child.try_wait() {
            exited = Some(st);
            break;
        }
    }
    let log = rec.log();
    let code = exited.and_then(|s| s.code());
    assert_eq!(code, Some(1), "the recorder must stop with exit 1: {log}");
    assert!(
        log.contains("recorder_node: error: bag") && log.contains(bag.to_str().unwrap()),
        "the error names the file: {log}"
    );
    c.close(Duration::from_millis(100));
}

/// launch_scripts/record.sh: starts the recorder, runs the command (an rclpy publisher),
/// stops the recorder cleanly; the bag is complete and holds what was published.
#[test]
fn record_sh_wraps_a_run() {
    let domain = 208;
    let bag = bag_path("record_sh");
    let script = workspace_root().join("tests/python/recorder_rclpy_pub.py");
    let mut cmd = Command::new("bash");
    ros_env(&mut cmd, domain);
    cmd.env("RECORDER_BIN", env!("CARGO_BIN_EXE_recorder_node"))
        .arg(workspace_root().join("launch_scripts/record.sh"))
        .args([
            "run",
            "--out",
            bag.to_str().unwrap(),
            "--select",
            "/py/.*",
            "--",
        ])
        .arg(venv_python())
        .arg(&script)
        .args(["--count", "30", "--timeout", "40"])
        .args(["--wait-for", "/py/latched,/py/wrench,/py/joints,/py/odom"]);
    let mut p = spawn(cmd);
    let st = p.wait_exit(Duration::from_secs(120));
    let out = p.stdout_text();
    let log = p.log();
    assert!(
        st.is_some_and(|s| s.success()),
        "record.sh run: {st:?}: {log}"
    );
    assert!(log.contains("record.sh: recorded"), "{log}");
    let published: Value = serde_json::from_str(&out).expect("publisher JSON");
    assert_eq!(published["ok"], json!(true), "{log}");
    let p = &published["published"];
    let expected = json!({
        "topics": {
            "/py/latched": {"type": "std_msgs/msg/String", "messages": p["/py/latched"],
                            "match": "exact", "durability": "transient_local"},
            "/py/wrench": {"type": "geometry_msgs/msg/WrenchStamped",
                           "messages": p["/py/wrench"], "match": "exact"},
        },
        "absent": ["/py/int"],
    });
    let res = check_bag("full", &bag, &expected);
    let rec_log = std::fs::read_to_string(bag.with_extension("log")).unwrap_or_default();
    assert_ok(&res, &rec_log);
}

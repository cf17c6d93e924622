//! Interop of the demo node (coop_runtime on ros2-client/rustdds) with real rclpy on
//! Fast DDS: topics both ways, the node graph, the parameter services as `ros2 param`
//! uses them, /rosout, start-up errors and signals. Every wait is bounded.

use crate::common;

use std::time::Duration;

use common::{domain, peer, spawn_demo};
use serde_json::Value;

const PEER_TIMEOUT: Duration = Duration::from_secs(60);

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn rclpy_subscriber_gets_wrench_with_every_field() {
    let d = domain(0);
    let _demo = spawn_demo(
        d,
        &[
            "--ros-args",
            "-r",
            "__ns:=/arm1",
            "-p",
            "stiffness:=321.5",
            "-p",
            "frame_id:=ft_test",
        ],
    );
    let r = peer(
        d,
        &[
            "sub",
            "--topic",
            "/arm1/wrench",
            "--count",
            "3",
            "--timeout",
            "30",
        ],
        PEER_TIMEOUT,
    );
    assert_eq!(r["ok"], true, "{r}");
    eprintln!("rclpy: first wrench after {:.2} s", f(&r["seconds"]));
    let msgs = r["messages"].as_array().unwrap();
    let mut last_count = None;
    for m in msgs {
        assert_eq!(m["frame_id"], "ft_test");
        let force: Vec<f64> = m["force"].as_array().unwrap().iter().map(f).collect();
        assert_eq!(force, vec![321.5, 20.0, 6.0]);
        let torque: Vec<f64> = m["torque"].as_array().unwrap().iter().map(f).collect();
        assert_eq!(&torque[..2], &[0.0, 0.0]);
        if let Some(prev) = last_count {
            assert_eq!(torque[2], prev + 1.0, "reliable, in order, none lost");
        }
        last_count = Some(torque[2]);
        let stamp = f(&m["sec"]) + f(&m["nanosec"]) * 1e-9;
        let nanosec = m["nanosec"].as_u64().unwrap();
        assert!(nanosec < 1_000_000_000);
        assert!(
            (stamp - f(&r["wall_now"])).abs() < 10.0,
            "wall-clock stamp {stamp} vs {}",
            r["wall_now"]
        );
    }
}

#[test]
fn rclpy_publisher_reaches_demo_and_in_memory_relay() {
    let d = domain(1);
    let _demo = spawn_demo(d, &["--with-relay", "--ros-args", "-r", "__ns:=/t2"]);
    let r = peer(
        d,
        &[
            "echo",
            "--input",
            "/t2/input",
            "--output",
            "/t2/output",
            "--extra",
            "/t2/relay_out",
            "--timeout",
            "30",
        ],
        PEER_TIMEOUT,
    );
    assert_eq!(r["ok"], true, "{r}");
    eprintln!("rclpy: echo and relay after {:.2} s", f(&r["seconds"]));
    let out = r["heard"]["/t2/output"][0].as_str().unwrap();
    assert!(out.starts_with("echo: hello "), "{out}");
    let relay = r["heard"]["/t2/relay_out"][0].as_str().unwrap();
    assert!(relay.starts_with("relay: echo: hello "), "{relay}");
    // Both nodes of the one process are in the graph.
    let g = peer(d, &["graph", "--node", "/t2/relay"], PEER_TIMEOUT);
    assert_eq!(g["ok"], true, "{g}");
    let nodes = g["nodes"].as_array().unwrap();
    assert!(nodes.contains(&serde_json::json!(["demo", "/t2"])), "{g}");
    assert!(nodes.contains(&serde_json::json!(["relay", "/t2"])), "{g}");
}

#[test]
fn node_graph_shows_namespace_name_and_topics() {
    let d = domain(2);
    let _demo = spawn_demo(
        d,
        &[
            "--ros-args",
            "-r",
            "__ns:=/arm7",
            "-r",
            "__node:=left",
            "-r",
            "wrench:=/sensors/left_wrench",
        ],
    );
    let g = peer(
        d,
        &["graph", "--node", "/arm7/left", "--timeout", "30"],
        PEER_TIMEOUT,
    );
    assert_eq!(g["ok"], true, "{g}");
    eprintln!("rclpy: node in graph after {:.2} s", f(&g["seconds"]));
    let topics = g["topics"].as_array().unwrap();
    let has = |t: &str, ty: &str| topics.contains(&serde_json::json!([t, [ty]]));
    // Discovery of topics may trail the node by a moment: ask again if needed.
    let g = if has("/sensors/left_wrench", "geometry_msgs/msg/WrenchStamped") {
        g
    } else {
        std::thread::sleep(Duration::from_secs(2));
        peer(d, &["graph", "--node", "/arm7/left"], PEER_TIMEOUT)
    };
    let topics = g["topics"].as_array().unwrap();
    let has = |t: &str, ty: &str| topics.contains(&serde_json::json!([t, [ty]]));
    assert!(
        has("/sensors/left_wrench", "geometry_msgs/msg/WrenchStamped"),
        "{g}"
    );
    assert!(has("/arm7/input", "std_msgs/msg/String"), "{g}");
    assert!(has("/arm7/output", "std_msgs/msg/String"), "{g}");
    // `ros2 node info`: endpoints attributed to our node.
    let by = |k: &str, t: &str, ty: &str| {
        g[k].as_array()
            .unwrap()
            .contains(&serde_json::json!([t, [ty]]))
    };
    assert!(
        by(
            "publishers",
            "/sensors/left_wrench",
            "geometry_msgs/msg/WrenchStamped"
        ),
        "{g}"
    );
    assert!(
        by("publishers", "/arm7/output", "std_msgs/msg/String"),
        "{g}"
    );
    assert!(by("publishers", "/rosout", "rcl_interfaces/msg/Log"), "{g}");
    assert!(
        by("subscribers", "/arm7/input", "std_msgs/msg/String"),
        "{g}"
    );
    for srv in [
        "get_parameters",
        "set_parameters",
        "list_parameters",
        "describe_parameters",
        "get_parameter_types",
        "set_parameters_atomically",
    ] {
        let ty = format!(
            "rcl_interfaces/srv/{}",
            srv.split('_')
                .map(|w| {
                    let mut c = w.chars();
                    c.next()
                        .unwrap()
                        .to_uppercase()
                        .chain(c)
                        .collect::<String>()
                })
                .collect::<String>()
        );
        assert!(
            by("services", &format!("/arm7/left/{srv}"), &ty),
            "{srv} ({ty}) missing: {g}"
        );
    }
}

#[test]
fn parameters_list_get_set_describe_refuse_like_ros2_param() {
    let d = domain(3);
    let dir = std::env::temp_dir().join(format!("coop_rt_params_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("demo.yaml");
    std::fs::write(
        &file,
        "/**:\n  ros__parameters:\n    rate_hz: 50\n    frame_id: wild\n\
         /p3/demo:\n  ros__parameters:\n    frame_id: specific\n    sample_time: 0.05\n",
    )
    .unwrap();
    let file_s = file.to_str().unwrap();
    let _demo = spawn_demo(
        d,
        &[
            "--ros-args",
            "-r",
            "__ns:=/p3",
            "--params-file",
            file_s,
            "-p",
            "rate_hz:=25",
        ],
    );
    let r = peer(
        d,
        &["params", "--node", "/p3/demo", "--timeout", "30"],
        PEER_TIMEOUT,
    );
    assert_eq!(r["ok"], true, "{r}");
    eprintln!(
        "rclpy: parameter services ready after {:.2} s",
        f(&r["discovery_seconds"])
    );
    let names: Vec<&str> = r["list"]["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for n in [
        "damping",
        "enabled",
        "flags",
        "frame_id",
        "gains",
        "ids",
        "joint_names",
        "mass",
        "rate_hz",
        "robot_name",
        "sample_time",
        "stiffness",
        "use_sim_time",
    ] {
        assert!(names.contains(&n), "{n} not listed: {names:?}");
    }
    // Precedence: -p over node-specific over wildcard over default.
    let get = &r["get"];
    assert_eq!(get["rate_hz"], 25);
    assert_eq!(get["frame_id"], "specific");
    assert_eq!(get["stiffness"], 200.0);
    assert_eq!(get["enabled"], true);
    assert_eq!(get["robot_name"], "demo_robot");
    assert_eq!(get["gains"], serde_json::json!([1.0, 2.0, 3.0]));
    assert_eq!(get["ids"], serde_json::json!([1, 2]));
    assert_eq!(get["joint_names"], serde_json::json!(["j1", "j2"]));
    assert_eq!(get["flags"], serde_json::json!([true, false]));
    assert_eq!(get["use_sim_time"], false);
    assert_eq!(get["no_such_param"], Value::Null);
    assert_eq!(
        r["types"],
        serde_json::json!([3, 2, 1, 4, 4, 8, 7, 9, 6, 1, 0])
    );
    let ds = r["describe"].as_array().unwrap();
    assert_eq!(ds[0]["name"], "stiffness");
    assert_eq!(ds[0]["type"], 3);
    assert_eq!(
        ds[0]["description"],
        "Translational impedance stiffness K [N/m]"
    );
    assert_eq!(
        ds[0]["floating_point_range"],
        serde_json::json!([[0.0, 10000.0, 0.0]])
    );
    assert_eq!(ds[0]["read_only"], false);
    assert_eq!(ds[1]["integer_range"], serde_json::json!([[1, 1000, 0]]));
    assert_eq!(ds[2]["read_only"], true);
    let set = &r["set"];
    let ok = |k: &str| set[k][0]["successful"].as_bool().unwrap();
    let reason = |k: &str| set[k][0]["reason"].as_str().unwrap().to_string();
    assert!(ok("stiffness_ok"), "{set}");
    assert!(ok("gains_ok"), "{set}");
    assert!(!ok("stiffness_out_of_range"));
    assert_eq!(
        reason("stiffness_out_of_range"),
        "Parameter {stiffness} doesn't comply with floating point range: 20000 is not in [0, 10000]."
    );
    assert!(!ok("stiffness_unstable"));
    assert!(
        reason("stiffness_unstable")
            .starts_with("stiffness 9000 makes the impedance unstable at Ts=0.05 s"),
        "{}",
        reason("stiffness_unstable")
    );
    assert_eq!(
        reason("stiffness_wrong_type"),
        "Wrong parameter type, parameter {stiffness} is of type {double}, setting it to {string} is not allowed."
    );
    assert_eq!(
        reason("robot_name_read_only"),
        "parameter 'robot_name' cannot be set because it is read-only"
    );
    assert_eq!(
        reason("undeclared"),
        "parameter 'no_such_param' has not been declared"
    );
    assert_eq!(r["atomic_bad"]["successful"], false);
    // Refused sets left the old values; the accepted ones took.
    assert_eq!(r["after"]["stiffness"], 350.0);
    assert_eq!(r["after"]["damping"], 20.0);
    assert_eq!(r["after"]["robot_name"], "demo_robot");
    assert_eq!(r["after"]["gains"], serde_json::json!([4.0, 5.0]));
    // Accepted sets, and only those, were announced on /parameter_events.
    let ev = r["events"].as_array().unwrap();
    let changed: Vec<&Value> = ev
        .iter()
        .flat_map(|e| e["changed"].as_array().unwrap())
        .collect();
    assert_eq!(
        changed,
        vec![
            &serde_json::json!(["stiffness", 350.0]),
            &serde_json::json!(["gains", [4.0, 5.0]])
        ],
        "{r}"
    );
    // The running loop uses the new stiffness without a restart.
    let w = peer(
        d,
        &["sub", "--topic", "/p3/wrench", "--count", "2"],
        PEER_TIMEOUT,
    );
    assert_eq!(w["ok"], true, "{w}");
    assert_eq!(w["messages"][1]["force"][0], 350.0, "{w}");
    assert_eq!(w["messages"][1]["frame_id"], "specific");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rosout_records_reach_rclpy() {
    let d = domain(4);
    let _demo = spawn_demo(d, &["--ros-args", "-r", "__ns:=/arm3"]);
    let r = peer(
        d,
        &[
            "log",
            "--node-logger",
            "arm3.demo",
            "--count",
            "1",
            "--timeout",
            "30",
        ],
        PEER_TIMEOUT,
    );
    assert_eq!(r["ok"], true, "{r}");
    let rec = &r["records"][0];
    assert_eq!(rec["level"], 20, "{r}");
    assert_eq!(rec["name"], "arm3.demo");
    assert!(
        rec["file"].as_str().unwrap().ends_with("coop_demo_node.rs"),
        "{r}"
    );
    assert!(rec["line"].as_u64().unwrap() > 0);
}

#[test]
fn sigterm_and_sigint_exit_zero() {
    for (i, sig) in ["-TERM", "-INT"].iter().enumerate() {
        let mut demo = spawn_demo(domain(5 + i as u16), &["--ros-args", "-r", "__ns:=/s"]);
        assert!(
            demo.wait_for_log("demo up", Duration::from_secs(20)),
            "no start-up log: {}",
            demo.log()
        );
        demo.signal(sig);
        let st = demo
            .wait_exit(Duration::from_secs(10))
            .expect("exit after signal");
        assert_eq!(st.code(), Some(0), "{sig}: {}", demo.log());
        assert!(demo.log().contains("shutting down after"));
    }
}

fn start_failure(args: &[&str]) -> (Option<i32>, String) {
    let mut demo = spawn_demo(domain(7), args);
    let st = demo
        .wait_exit(Duration::from_secs(20))
        .expect("the node must stop by itself");
    (st.code(), demo.log())
}

#[test]
fn malformed_parameters_stop_the_node_with_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("coop_rt_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "wrong_type.yaml",
            "/**:\n  ros__parameters:\n    stiffness: high\n",
            "stiffness",
            "is of type {double}, setting it to {string}",
        ),
        (
            "unknown.yaml",
            "demo:\n  ros__parameters:\n    stifness: 1.0\n",
            "stifness",
            "not a parameter of this node",
        ),
        (
            "range.yaml",
            "/demo:\n  ros__parameters:\n    stiffness: 20000.0\n",
            "stiffness",
            "floating point range",
        ),
        (
            "int_for_double.yaml",
            "/**:\n  ros__parameters:\n    damping: 20\n",
            "damping",
            "setting it to {integer}",
        ),
        (
            "syntax.yaml",
            "/**:\n  ros__parameters:\n    stiffness: [1.0,\n",
            "",
            "YAML",
        ),
    ];
    for (name, text, param, why) in cases {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let (code, err) = start_failure(&["--ros-args", "--params-file", file.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(file.to_str().unwrap()),
            "{name}: file not named: {err}"
        );
        assert!(
            err.contains(&format!("'{param}'")) || param.is_empty(),
            "{name}: {err}"
        );
        assert!(err.contains(why), "{name}: reason missing: {err}");
    }
    // Cross-parameter validation at start.
    let (code, err) = start_failure(&[
        "--ros-args",
        "-p",
        "sample_time:=0.1",
        "-p",
        "stiffness:=5000.0",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("makes the impedance unstable"), "{err}");
    // Command line errors.
    let (code, err) = start_failure(&["--ros-args", "-p", "rate_hz:=0"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("-p rate_hz") && err.contains("integer range"),
        "{err}"
    );
    let (code, err) = start_failure(&["--ros-args", "--bogus"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("unknown ROS argument '--bogus'"), "{err}");
    let (code, err) = start_failure(&["--ros-args", "--params-file", "/nonexistent/p.yaml"]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("/nonexistent/p.yaml") && err.contains("cannot read"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn use_sim_time_follows_rclpy_clock() {
    let d = domain(8);
    let _demo = spawn_demo(
        d,
        &["--ros-args", "-r", "__ns:=/sim", "-p", "use_sim_time:=true"],
    );
    let r = peer(
        d,
        &[
            "clock",
            "--topic",
            "/sim/wrench",
            "--count",
            "5",
            "--timeout",
            "30",
        ],
        PEER_TIMEOUT,
    );
    assert_eq!(r["ok"], true, "{r}");
    let stamps: Vec<f64> = r["stamps"].as_array().unwrap().iter().map(f).collect();
    let last_sim = f(&r["last_sim"]);
    for w in stamps.windows(2) {
        assert!(w[1] >= w[0], "sim time runs forward: {stamps:?}");
    }
    for s in &stamps {
        assert!(
            *s >= 1000.0 && *s <= last_sim + 1e-6,
            "{s} not in [1000, {last_sim}]"
        );
    }
}

#[test]
fn log_level_from_the_command_line() {
    let mut demo = spawn_demo(domain(9), &["--ros-args", "--log-level", "warn"]);
    // The node logs at INFO only: nothing may reach stderr, yet it runs.
    std::thread::sleep(Duration::from_secs(2));
    demo.signal("-TERM");
    let st = demo.wait_exit(Duration::from_secs(10)).expect("exit");
    assert_eq!(st.code(), Some(0));
    let err = demo.log();
    assert!(!err.contains("[INFO]"), "{err}");
    let (code, err) = start_failure(&["--ros-args", "--log-level", "loud"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("bad log level 'loud'"), "{err}");
}

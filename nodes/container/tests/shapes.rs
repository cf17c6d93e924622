//! The paper's team in the three deployment shapes (launch_scripts/shape_team.sh): the same lockstep run gives
//! bit-identical results whichever shape runs it; a node in a container and one in its own process talk both
//! ways; an rclpy peer sees the same graph and parameters in every shape.
//!
//! Release binaries make the runs take seconds: `cargo test -p coop_container --release`. The node binaries
//! are built next to coop_container (same target dir and profile) when they are missing.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Mutex, MutexGuard, Once};
use std::time::{Duration, Instant};

use coop_test_support::{logs_text, ros_env, venv_python};

const NODE_BINS: &[(&str, &str)] = &[
    ("coop_arm_node", "arm_node"),
    ("coop_base_coordinator_node", "base_coordinator_node"),
    ("coop_object_trajectory_node", "object_trajectory_node"),
    ("coop_sim_bridge_node", "sim_bridge_node"),
    ("coop_internal_wrench_node", "internal_wrench_node"),
    ("coop_supervisor_node", "supervisor_node"),
];

/// The tests run whole teams: one at a time, so that two teams never share the 2 cores.
static SERIAL: Mutex<()> = Mutex::new(());
fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

use coop_test_support::workspace_root as root;

fn bin_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_coop_container"))
        .parent()
        .unwrap()
        .to_path_buf()
}

static BUILD: Once = Once::new();

/// The node binaries beside coop_container (built once if missing).
fn ensure_bins() -> PathBuf {
    let dir = bin_dir();
    BUILD.call_once(|| {
        if NODE_BINS.iter().all(|(_, b)| dir.join(b).exists()) {
            return;
        }
        let mut cmd = Command::new(env!("CARGO"));
        cmd.current_dir(root()).arg("build").arg("--bins");
        if dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        for (p, _) in NODE_BINS {
            cmd.args(["-p", p]);
        }
        cmd.env("CARGO_TARGET_DIR", dir.parent().unwrap());
        let st = cmd.status().expect("cargo build of the node binaries");
        assert!(st.success(), "building the node binaries failed");
    });
    dir
}

fn log_dir(tag: &str) -> PathBuf {
    coop_test_support::run_dir("coop_composition", tag)
}

fn launcher(shape: &str, domain: u16, duration: &str, logs: &Path, timeout_s: u32) -> Command {
    launcher_with(shape, "single", domain, duration, logs, timeout_s)
}

/// As [`launcher`] with the containers' executor (`single`: one thread per container, `threads`).
fn launcher_with(
    shape: &str,
    executor: &str,
    domain: u16,
    duration: &str,
    logs: &Path,
    timeout_s: u32,
) -> Command {
    let mut cmd = Command::new("bash");
    cmd.current_dir(root())
        .arg("launch_scripts/shape_team.sh")
        .args(["--shape", shape, "--params", "params/paper_unbiased.yaml"])
        .args(["--mode", "lockstep", "--duration", duration, "--rt", "off"])
        .args(["--timeout", &timeout_s.to_string()])
        .args(["--executor", executor])
        .arg("--log-dir")
        .arg(logs)
        .env("COOP_BIN_DIR", ensure_bins())
        .stdin(Stdio::null());
    ros_env(&mut cmd, domain);
    cmd
}

fn wait_child(child: &mut Child, timeout: Duration) -> Option<ExitStatus> {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if let Ok(Some(st)) = child.try_wait() {
            return Some(st);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

fn summary(dir: &Path) -> serde_json::Value {
    let p = dir.join("sim_summary.json");
    let t = std::fs::read_to_string(&p)
        .unwrap_or_else(|e| panic!("{}: {e}\n{}", p.display(), logs_text(dir)));
    serde_json::from_str(&t).unwrap()
}

/// Runs the paper's team for `duration` s of trajectory time in a shape; returns the sim bridge's summary.
fn run_shape(shape: &str, domain: u16, duration: &str) -> serde_json::Value {
    run_shape_with(shape, "single", domain, duration)
}

fn run_shape_with(shape: &str, executor: &str, domain: u16, duration: &str) -> serde_json::Value {
    run_shape_recorded(shape, executor, domain, duration, false).0
}

/// As [`run_shape_with`], recording every topic (`--record`) when `record`: also returns the recorder's
/// per-topic counts (`record_summary.json`).
fn run_shape_recorded(
    shape: &str,
    executor: &str,
    domain: u16,
    duration: &str,
    record: bool,
) -> (serde_json::Value, Option<serde_json::Value>) {
    let logs = log_dir(&format!("{shape}_{executor}_{domain}"));
    let mut cmd = launcher_with(shape, executor, domain, duration, &logs, 240);
    if record {
        cmd.arg("--record").arg(logs.join("bag"));
    }
    let out = cmd.output().expect("run shape_team.sh");
    assert!(
        out.status.success(),
        "shape {shape}: {}\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        logs_text(&logs)
    );
    let read = |name: &str| -> serde_json::Value {
        let p = logs.join(name);
        serde_json::from_str(
            &std::fs::read_to_string(&p)
                .unwrap_or_else(|e| panic!("{}: {e}\n{}", p.display(), logs_text(&logs))),
        )
        .unwrap()
    };
    // the recorder's counts, with the supervisor's wait for it
    let counts = record.then(|| {
        let mut c = read("record_summary.json");
        c["recorder_wait"] = read("supervisor_summary.json")["recorder_wait"].clone();
        c
    });
    (summary(&logs), counts)
}

/// The bits a run must reproduce: world state hash, last references (hash and values, as printed: the
/// shortest round-trip form, so equal text is equal bits), final object and platform poses, steps.
fn fingerprint(s: &serde_json::Value) -> serde_json::Value {
    serde_json::json!({
        "steps": s["steps"],
        "start_step": s["start_step"],
        "state_hash": s["state_hash"],
        "last_reference_hash": s["last_reference_hash"],
        "last_reference_positions": s["last_reference_positions"],
        "final_object_pose": s["final_object_pose"],
        "final_platform_poses": s["final_platform_poses"],
        "stop_reason": s["stop_reason"],
    })
}

fn speed(s: &serde_json::Value) -> f64 {
    s["steps"].as_f64().unwrap() * 1e-3 / s["wall_time"].as_f64().unwrap()
}

/// World state hash after the shapes' 1.0 s lockstep run of params/paper_unbiased.yaml in the ideal world
/// (params/world_paper.yaml).
const IDEAL_PROFILE_STATE_HASH: &str = "0ac60d7b79b7862b";

/// The topics with one message (at least) of every lockstep step, stamped with its time: the sim's clock
/// and sensors, every arm's reference, the desired twist and the platforms' commands.
const STEP_TOPICS: &[&str] = &[
    "/clock",
    "/joint_states",
    "/wrench",
    "/joint_reference",
    "/object/desired_twist",
    "/cmd_vel",
];

/// The steps (stamp in ms of simulated time) each topic of the bag folder `dir` holds a message of: the
/// stamp is the first field of every per-step message (a Header's, or the Clock's), after the 4-byte
/// CDR encapsulation.
fn bag_steps(
    dir: &serde_json::Value,
) -> std::collections::BTreeMap<String, std::collections::BTreeSet<u64>> {
    let dir = Path::new(dir.as_str().expect("the summary's bag folder"));
    let mut steps: std::collections::BTreeMap<String, std::collections::BTreeSet<u64>> =
        Default::default();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "mcap") {
            continue;
        }
        let bytes = std::fs::read(&p).unwrap();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            if m.data.len() < 12 {
                continue;
            }
            let sec = i32::from_le_bytes(m.data[4..8].try_into().unwrap());
            let nsec = u32::from_le_bytes(m.data[8..12].try_into().unwrap());
            let ms = (i64::from(sec) * 1_000_000_000 + i64::from(nsec) + 500_000) / 1_000_000;
            steps
                .entry(m.channel.topic.clone())
                .or_default()
                .insert(ms.max(0) as u64);
        }
    }
    steps
}

#[test]
fn lockstep_results_are_bit_identical_in_every_shape() {
    let _serial = serial();
    // The containers with either executor (single: one thread per container, the default;
    // threads: a thread per node).
    // The single-executor runs record every topic (--record: the team shape's recorder is a component of
    // its container, the others' a process over DDS): recording changes no result, and the bag holds
    // every message the publishers say they published.
    let mut recorded = vec![];
    let runs: Vec<(String, serde_json::Value)> = [
        ("process", "single", 230, true),
        ("robot", "single", 231, true),
        ("team", "single", 232, true),
        ("robot", "threads", 35, false),
        ("team", "threads", 36, false),
    ]
    .into_iter()
    .map(|(shape, ex, d, record)| {
        let (s, counts) = run_shape_recorded(shape, ex, d, "1.0", record);
        if let Some(c) = counts {
            recorded.push((shape, s["steps"].as_u64().unwrap(), c));
        }
        (format!("{shape} --executor {ex}"), s)
    })
    .collect();
    for (shape, steps, c) in &recorded {
        let topic = |name: &str| {
            c["topics"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| t["topic"] == name)
                .cloned()
                .unwrap_or_else(|| panic!("shape {shape}: {name} not recorded: {c}"))
        };
        eprintln!(
            "shape {shape}: recorded {} messages ({} recorder), {} missing",
            c["messages"], c["source"], c["missing"]
        );
        // the publishers' counts: one sensor message of each arm per step (and one per resend of a
        // step, over DDS)
        for arm in ["arm1", "arm2", "arm3", "arm4"] {
            for t in ["joint_states", "wrench"] {
                let t = topic(&format!("/{arm}/{t}"));
                let published = t["published"].as_u64().unwrap();
                assert!(published >= *steps, "shape {shape}: {t} ({steps} steps)");
                if *shape == "team" {
                    assert_eq!(published, *steps, "shape {shape}: {t}");
                }
            }
        }
        assert_eq!(
            c["source"],
            if *shape == "team" { "container" } else { "dds" }
        );
        // In memory nothing can be lost. A recorder process over DDS is a late joiner, as `ros2 bag record`
        // is: it subscribes to a topic once it has discovered it. The supervisor holds the hardware at
        // step 0 until the recorder holds every step topic from its first message (recorder.node, set
        // by the launchers), the writers' transient-local history bringing what they wrote before it
        // matched: so nothing may be missing in any shape, and the bag holds every step from step 0.
        let missing = c["missing"].as_u64().unwrap();
        assert_eq!(
            missing, 0,
            "shape {shape}: messages missing from the bag: {c}"
        );
        if *shape == "team" {
            continue;
        }
        let bag = bag_steps(&c["bag"]);
        for t in c["topics"].as_array().unwrap() {
            let name = t["topic"].as_str().unwrap();
            assert_eq!(t["missing"], 0, "shape {shape}: {name}: {t}");
            if STEP_TOPICS.iter().any(|r| name.ends_with(r)) {
                let held = bag.get(name).cloned().unwrap_or_default();
                let lacking: Vec<u64> = (0..*steps).filter(|k| !held.contains(k)).collect();
                assert!(
                    lacking.is_empty(),
                    "shape {shape}: {name}: steps {lacking:?} are not in the bag ({steps} steps): {t}"
                );
            }
        }
        assert_eq!(
            c["recorder_wait"]["outcome"], "held every step topic from the first message",
            "shape {shape}: {}",
            c["recorder_wait"]
        );
        eprintln!("shape {shape}: every step of every step topic is in the bag, from step 0");
    }
    let reference = fingerprint(&runs[0].1);
    assert_eq!(reference["stop_reason"], "duration reached");
    assert!(reference["steps"].as_u64().unwrap() > 1000, "{reference}");
    // The ideal profile stays as it is: its figures (the main job's ideal runs: sigma(f1) 0.133 N,
    // sigma(f4) 0.077 N) are the lower bound the hardware profile is measured against. A change of the
    // ideal world, the control laws or the lockstep start changes this hash: re-measure those figures
    // (README, the main job's Profiles section) and write the new hash here in the same commit.
    assert_eq!(
        reference["state_hash"], IDEAL_PROFILE_STATE_HASH,
        "the ideal profile's 1 s lockstep run changed: {reference}"
    );
    for (shape, s) in &runs {
        eprintln!(
            "shape {shape}: {} steps, {:.2} simulated s per wall s, {} resends",
            s["steps"],
            speed(s),
            s["resends"]
        );
        assert_eq!(
            fingerprint(s),
            reference,
            "shape {shape} differs from the process shape"
        );
    }
}

#[test]
fn a_container_and_a_separate_process_talk_both_ways() {
    let _serial = serial();
    // The sim bridge alone in its own process; every other node in one coop_container: the arms need the
    // sim's sensors (process -> container) and the sim needs every arm's reference (container -> process).
    let bins = ensure_bins();
    let domain = 100;
    let logs = log_dir("mixed");
    let p = "params/paper_unbiased.yaml";
    let role = |r: &str| ["--params-file".to_string(), format!("params/{r}.yaml")];
    let mut c = vec![];
    for a in ["arm1", "arm2", "arm3", "arm4"] {
        c.extend(["--node", "arm", "--ros-args", "-r"].map(String::from));
        c.push(format!("__ns:=/{a}"));
        c.extend(role("arm"));
        c.extend(["--params-file", p, "--"].map(String::from));
    }
    for pl in ["platform1", "platform2"] {
        c.extend(["--node", "base_coordinator", "--ros-args", "-r"].map(String::from));
        c.push(format!("__ns:=/{pl}"));
        c.extend(role("base_coordinator"));
        c.extend(["--params-file", p, "--"].map(String::from));
    }
    c.extend(["--node", "object_trajectory", "--ros-args"].map(String::from));
    c.extend(role("object_trajectory"));
    c.extend(["--params-file", p, "--"].map(String::from));
    // the team's supervisor (the owner of /team/status), with the trajectory
    c.extend(["--node", "supervisor", "--ros-args"].map(String::from));
    c.extend(role("supervisor"));
    c.extend(
        [
            "--params-file",
            p,
            "-p",
            "team.arms:=[arm1, arm2, arm3, arm4]",
        ]
        .map(String::from),
    );
    c.extend(["-p", "team.platforms:=[platform1, platform2]"].map(String::from));
    let mut cmd = Command::new(bins.join("coop_container"));
    cmd.current_dir(root())
        .args(["--rt", "off"])
        .args(&c)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(logs.join("container.log")).unwrap());
    ros_env(&mut cmd, domain);
    let mut container = cmd.spawn().unwrap();
    let mut sim = Command::new(bins.join("sim_bridge_node"));
    sim.current_dir(root())
        .arg("--ros-args")
        .args(role("sim_bridge"))
        .args(["--params-file", p, "-p", "duration:=1.0", "-p"])
        .arg(format!(
            "summary_file:={}",
            logs.join("sim_summary.json").display()
        ))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(logs.join("sim_bridge.log")).unwrap());
    ros_env(&mut sim, domain);
    let mut sim = sim.spawn().unwrap();
    let st = wait_child(&mut sim, Duration::from_secs(180));
    // SIGINT stops every node of the container, exit code 0.
    unsafe { libc::kill(container.id() as i32, libc::SIGINT) };
    let cst = wait_child(&mut container, Duration::from_secs(20));
    assert!(
        st.is_some_and(|s| s.success()),
        "sim: {st:?}\n{}",
        logs_text(&logs)
    );
    assert!(
        cst.is_some_and(|s| s.success()),
        "container after SIGINT: {cst:?}\n{}",
        logs_text(&logs)
    );
    let mixed = summary(&logs);
    let team = run_shape("team", 101, "1.0");
    assert_eq!(fingerprint(&mixed), fingerprint(&team));
}

fn graph(shape: &str, domain: u16) -> serde_json::Value {
    let logs = log_dir(&format!("graph_{shape}"));
    // duration 0: the team runs until it is stopped. In a process group of its own, so that every
    // node is gone when this ends, whatever the script did.
    let mut team = launcher(shape, domain, "0.0", &logs, 120)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .process_group(0)
        .spawn()
        .unwrap();
    let nodes = "/arm1/arm,/arm2/arm,/arm3/arm,/arm4/arm,/platform1/base_coordinator,/platform2/base_coordinator,/object_trajectory,/internal_wrench,/sim_bridge";
    let mut py = Command::new(venv_python());
    py.arg(root().join("tests/python/composition_graph.py"))
        .args(["--nodes", nodes, "--timeout", "40"])
        .stdin(Stdio::null());
    ros_env(&mut py, domain);
    let out = py.output().unwrap();
    // SIGTERM, not SIGINT: a shell started where SIGINT is ignored (a CI runner under nohup, a
    // background job) cannot trap SIGINT, and its nodes ran on for good
    unsafe { libc::kill(team.id() as i32, libc::SIGTERM) };
    let _ = wait_child(&mut team, Duration::from_secs(20));
    unsafe { libc::kill(-(team.id() as i32), libc::SIGKILL) };
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or("{}");
    let v: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| {
        panic!(
            "peer output {e}: {text}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert_eq!(v["ok"], true, "shape {shape}: {v}\n{}", logs_text(&logs));
    // The run's own log directory appears in file parameters: normalise it.
    let s = v.to_string().replace(logs.to_str().unwrap(), "<LOGDIR>");
    let mut v: serde_json::Value = serde_json::from_str(&s).unwrap();
    v.as_object_mut().unwrap().remove("discovery_seconds");
    v
}

#[test]
fn rclpy_sees_the_same_nodes_topics_and_parameters_in_every_shape() {
    let _serial = serial();
    let process = graph("process", 102);
    for (shape, d) in [("robot", 103), ("team", 104)] {
        let g = graph(shape, d);
        assert_eq!(g["nodes"], process["nodes"], "node names, shape {shape}");
        assert_eq!(g["topics"], process["topics"], "topics, shape {shape}");
        for (n, info) in process["per_node"].as_object().unwrap() {
            assert_eq!(g["per_node"][n], *info, "node {n}, shape {shape}");
        }
    }
    let arm = &process["per_node"]["/arm1/arm"]["parameters"];
    assert_eq!(arm["platform"][1], "platform1", "{arm}");
    assert!(process["topics"]
        .as_array()
        .unwrap()
        .iter()
        .any(|t| t[0] == "/arm1/joint_reference"));
}

#[test]
fn bad_configuration_exits_2_naming_the_node_and_parameter() {
    let _serial = serial();
    let out = Command::new(env!("CARGO_BIN_EXE_coop_container"))
        .current_dir(root())
        .args([
            "--rt",
            "off",
            "--node",
            "base_coordinator",
            "--ros-args",
            "-r",
            "__ns:=/platform1",
        ])
        .args([
            "--params-file",
            "params/paper_unbiased.yaml",
            "-p",
            "c_x:='fast'",
        ])
        .env("ROS_DOMAIN_ID", "105")
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("c_x") && err.contains("base_coordinator"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_coop_container"))
        .args(["--node", "teleporter"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("arm, base_coordinator"));
}

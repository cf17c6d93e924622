//! Faults, bad input and safety (issue 8), provoked for real: bad packets from an rclpy injector on the team's
//! topics, refused `ros2 param set`s, SIGKILLed nodes (restarted, resumed only by /team/resume), a biased
//! wrist sensor that drives the internal force over the limit, a node whose `ts` differs from the sim
//! bridge's, bad URDF/YAML/command lines. The team runs as separate processes (common::Team), not through
//! team.sh (which stops everyone when one node ends). ROS domains 190-199, one team at a time.
//! Needs the node binaries and recorder_node (`cargo build --release --bins`) and the venv.

use crate::common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

const PARAMS: &str = "params/team_2arms.yaml";
const ARMS: [&str; 2] = ["arm1", "arm2"];
const PLATFORMS: [&str; 1] = ["platform1"];

/// The two-arm team of [`PARAMS`] as separate processes (not started): `mode`, `duration` s, on `domain`,
/// logs in `logs`, `sim_extra` appended to the sim bridge's arguments.
fn two_arm_team(mode: &str, duration: f64, domain: u16, logs: &Path, sim_extra: &[&str]) -> Team {
    Team::new(
        PARAMS, &ARMS, &PLATFORMS, mode, duration, domain, logs, sim_extra,
    )
}

/// Waits (90 s at most) until the sim bridge has simulated 1 s.
fn wait_one_simulated_second(team: &Team, logs: &Path) {
    assert!(
        team.wait_log("sim_bridge", "progress: t = 1 s", Duration::from_secs(90))
            .is_some(),
        "{}",
        logs_text(logs)
    );
}

/// Waits (10 s at most) for the sim bridge's safe stop; the wall time from `since` to it, ms.
fn wait_safe_stop(team: &Team, logs: &Path, since: Instant) -> f64 {
    team.wait_log("sim_bridge", "STOPPED at step", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("no safe stop after the kill\n{}", logs_text(logs)));
    since.elapsed().as_secs_f64() * 1e3
}

/// The recorded bag, read by the Python mcap reader (tests/python/faults_bag_check.py).
fn bag_check(bag: &Path) -> serde_json::Value {
    let out = Command::new(venv_python())
        .arg(workspace_root().join("tests/python/faults_bag_check.py"))
        .arg(bag)
        .output()
        .expect("bag check");
    json_out(&out, "bag check")
}

fn lock() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn code(s: std::process::ExitStatus) -> Option<i32> {
    s.code()
}

fn json_out(out: &std::process::Output, what: &str) -> serde_json::Value {
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "{what}: output is not JSON ({e}): {text}\nstderr: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn diag_count(d: &serde_json::Value, node: &str, key: &str) -> u64 {
    d[node][key]
        .as_str()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("diagnostics of {node} have no '{key}': {:#}", d[node]))
}

/// (1) Bad packets on every subscribed topic and refused parameter sets in the middle of a lockstep run:
/// dropped, counted per topic and reason on /diagnostics, reported on /rosout at most once a second, and
/// they change nothing: the run is bit-identical to a clean one.
#[test]
fn bad_inputs_and_refused_parameter_sets_leave_a_lockstep_run_bit_identical() {
    let _g = lock();
    let duration = 2.5;
    // the clean reference run
    let clean = log_dir("faults_clean");
    let mut team = two_arm_team("lockstep", duration, 190, &clean, &[]);
    team.start_all();
    let s = team.wait("sim_bridge", Duration::from_secs(120));
    assert!(
        s.success(),
        "clean run: sim bridge {s}\n{}",
        logs_text(&clean)
    );
    team.stop_all();
    let a = read_json(&clean.join("sim_summary.json"));

    // the same run with the injector
    let logs = log_dir("faults_inject");
    let domain = 191;
    let joints: Vec<String> = (1..=7).map(|j| format!("right_lwr_joint_{j}")).collect();
    let mut inj = python(
        "faults_inject.py",
        &[
            "--arm",
            "arm1",
            "--platform",
            "platform1",
            "--joints",
            &joints.join(","),
            "--seconds",
            "2.5",
            "--rate",
            "20",
            "--param-node",
            "/arm1/arm",
        ],
        domain,
    );
    let inj = inj
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("injector");
    let mut team = two_arm_team("lockstep", duration, domain, &logs, &[]);
    team.start_all();
    let out = inj.wait_with_output().expect("injector");
    let s = team.wait("sim_bridge", Duration::from_secs(120));
    let res = json_out(&out, "injector");
    assert!(
        res["ok"].as_bool().unwrap_or(false),
        "{res:#}\n{}",
        logs_text(&logs)
    );
    assert!(s.success(), "sim bridge {s}\n{}", logs_text(&logs));
    team.stop_all();
    let b = read_json(&logs.join("sim_summary.json"));
    eprintln!(
        "injected {} rounds ({:?}) up to t = {:?} s",
        res["rounds"], res["sent"], res["clock_s"]
    );
    assert!(
        res["rounds"].as_u64().unwrap() >= 10,
        "too few injections: {res:#}"
    );
    assert_eq!(b["stop_reason"], "duration reached");
    assert!(b["fault"]["stopped"] == false, "{:#}", b["fault"]);
    for key in [
        "steps",
        "state_hash",
        "last_reference_hash",
        "final_object_pose",
        "final_platform_poses",
    ] {
        assert_eq!(
            a[key], b[key],
            "{key}: the injected run differs from the clean run"
        );
    }
    for arm in b["last_reference_positions"].as_array().unwrap() {
        assert!(arm
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x.as_f64().unwrap().is_finite()));
    }
    assert!(b["bad_inputs"].as_u64().unwrap() > 0);
    // counters per topic and reason, on /diagnostics
    let d = &res["diagnostics"];
    for key in [
        "dropped joint_states non-finite",
        "dropped joint_states wrong length",
        "dropped joint_states unknown joint names",
        "dropped wrench non-finite",
        "dropped /object/desired_twist non-finite",
        "dropped /object/desired_twist past step",
        "dropped /platform1/ee_compensation non-finite",
        "dropped joint_states past step (joint_states/wrench)",
    ] {
        assert!(
            diag_count(d, "/arm1/arm", key) > 0,
            "{key}: {:#}",
            d["/arm1/arm"]
        );
    }
    // arm2 shares the twist and the compensation topics, not arm1's own joint states and wrench
    for (key, want_some) in [
        ("dropped joint_states non-finite", false),
        ("dropped wrench non-finite", false),
        ("dropped /object/desired_twist non-finite", true),
        ("dropped /platform1/ee_compensation non-finite", true),
    ] {
        let n = diag_count(d, "/arm2/arm", key);
        assert_eq!(n > 0, want_some, "{key}: {:#}", d["/arm2/arm"]);
    }
    assert!(
        diag_count(
            d,
            "/platform1/base_coordinator",
            "dropped /arm1/ee_pose non-finite"
        ) > 0
    );
    for key in [
        "dropped /arm1/joint_reference non-finite",
        "dropped /arm1/joint_reference wrong length",
        "dropped /platform1/cmd_vel non-finite",
    ] {
        assert!(
            diag_count(d, "/sim_bridge", key) > 0,
            "{key}: {:#}",
            d["/sim_bridge"]
        );
    }
    // /rosout: reported, rate-limited (at most ~1 per second and node for the whole burst)
    let ro = res["rosout_drop_reports"].as_object().unwrap();
    let arm1: u64 = ro
        .iter()
        .filter(|(k, _)| k.contains("arm1"))
        .map(|(_, v)| v.as_u64().unwrap())
        .sum();
    assert!(
        (1..=12).contains(&arm1),
        "arm1's /rosout drop reports: {ro:?}"
    );
    // refused parameter sets, with the reason
    let replies = res["param_replies"].as_array().unwrap();
    assert_eq!(replies.len(), 4, "{replies:?}");
    for r in replies {
        assert_eq!(r["successful"], false, "accepted? {r}");
        assert!(r["reason"].as_str().unwrap().len() > 10, "{r}");
    }
    eprintln!("refusals: {replies:?}");
}

/// (2) SIGKILL of an arm in lockstep: the sim bridge stops the team (STOPPED, naming the arm) within
/// stale_stop_timeout instead of waiting forever; restarting the arm does not resume; /team/resume does.
#[test]
fn sigkill_of_an_arm_in_lockstep_stops_the_team_and_only_an_explicit_resume_restarts_it() {
    let _g = lock();
    let logs = log_dir("faults_kill_arm");
    let domain = 192;
    let mut team = two_arm_team(
        "lockstep",
        3.0,
        domain,
        &logs,
        &["-p", "fault_hold_time:=60.0"],
    );
    team.extra_args("supervisor", &["-p", "stale_stop_timeout:=0.5"]);
    team.start_all();
    wait_one_simulated_second(&team, &logs);
    let t_kill = Instant::now();
    team.kill("arm2");
    let stop_ms = wait_safe_stop(&team, &logs, t_kill);
    let sim_log = team.log("sim_bridge");
    let line = sim_log
        .lines()
        .find(|l| l.contains("STOPPED at step"))
        .unwrap()
        .to_string();
    assert!(
        line.contains("arm2 (/arm2/joint_reference) silent"),
        "{line}"
    );
    assert!(stop_ms < 2000.0, "stop {stop_ms:.0} ms after the kill");
    for n in ["arm1", "platform1", "object_trajectory", "sim_bridge"] {
        assert!(
            team.try_exit(n).is_none(),
            "{n} ended\n{}",
            logs_text(&logs)
        );
    }
    // the same arm again, same parameters: the team stays stopped
    team.start("arm2");
    assert!(team
        .wait_log("arm2", "up (", Duration::from_secs(20))
        .is_some());
    std::thread::sleep(Duration::from_secs(2));
    assert!(
        !team.log("sim_bridge").contains("RUNNING: resumed"),
        "resumed without a resume command"
    );
    let out = python(
        "faults_resume.py",
        &["--data", "test: arm2 restarted"],
        domain,
    )
    .output()
    .expect("resume");
    assert!(json_out(&out, "resume")["ok"].as_bool().unwrap());
    assert!(
        team.wait_log("sim_bridge", "RUNNING: resumed", Duration::from_secs(10))
            .is_some(),
        "{}",
        logs_text(&logs)
    );
    let s = team.wait("sim_bridge", Duration::from_secs(120));
    assert!(s.success(), "{s}\n{}", logs_text(&logs));
    team.stop_all();
    let sum = read_json(&logs.join("sim_summary.json"));
    let f = &sum["fault"];
    assert_eq!(sum["stop_reason"], "duration reached");
    assert!(f["reason"].as_str().unwrap().contains("arm2"), "{f:#}");
    assert_eq!(f["resumes"], 1);
    assert_eq!(f["faulty_arms"], serde_json::json!(["arm2"]));
    let sup = read_json(&logs.join("supervisor_summary.json"));
    eprintln!(
        "lockstep SIGKILL arm2: STOPPED {stop_ms:.0} ms (wall) after the kill, at step {} (detected {:.0} ms after arm2's last reference, {:.1} ms simulated); resumed once; {line}",
        f["step"],
        sup["fault"]["detect_wall_s"].as_f64().unwrap() * 1e3,
        sup["fault"]["detect_sim_s"].as_f64().unwrap() * 1e3
    );
}

/// (3) SIGKILL of the base coordinator in realtime: the team stops (platforms zero velocity, arms held),
/// the run ends with the fault (exit 3) and the recorder's bag is valid and ends at the fault.
#[test]
fn sigkill_of_a_base_coordinator_in_realtime_stops_the_team_and_the_bag_ends_at_the_fault() {
    let _g = lock();
    let logs = log_dir("faults_kill_coordinator");
    let domain = 193;
    let bag = logs.join("bag");
    let mut rec = recorder(
        &bag,
        &["/team/status", "/diagnostics", "/platform1/odom"],
        domain,
        &logs.join("recorder.log"),
    );
    let mut team = two_arm_team(
        "realtime",
        30.0,
        domain,
        &logs,
        &["-p", "fault_hold_time:=1.0"],
    );
    // this test is about the stop, not the start gate (the supervisor's own test refuses a late team):
    // on a loaded CI machine the process shape may not reach 90 % on time
    team.extra_args(
        "supervisor",
        &[
            "-p",
            "stale_stop_timeout:=0.5",
            "-p",
            "start_min_on_time_share:=0.0",
        ],
    );
    team.start_all();
    assert!(
        team.wait_log("sim_bridge", "RUNNING", Duration::from_secs(60))
            .is_some(),
        "{}",
        logs_text(&logs)
    );
    std::thread::sleep(Duration::from_millis(2500));
    let t_kill = Instant::now();
    team.kill("platform1");
    let stop_ms = wait_safe_stop(&team, &logs, t_kill);
    let s = team.wait("sim_bridge", Duration::from_secs(20));
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    for n in ["arm1", "arm2", "object_trajectory"] {
        assert!(
            team.try_exit(n).is_none(),
            "{n} ended\n{}",
            logs_text(&logs)
        );
    }
    team.stop_all();
    std::thread::sleep(Duration::from_millis(500));
    let _ = Command::new("kill")
        .args(["-INT", &rec.child.id().to_string()])
        .status();
    let rs = rec.wait(Duration::from_secs(20));
    assert!(rs.success(), "recorder {rs}");
    let sum = read_json(&logs.join("sim_summary.json"));
    let f = &sum["fault"];
    assert!(
        f["reason"]
            .as_str()
            .unwrap()
            .starts_with("stale inputs (stale_stop_timeout 0.5 s): platform1 base coordinator (/platform1/cmd_vel) silent"),
        "{f:#}"
    );
    assert!(f["held_steps"].as_u64().unwrap() > 500, "{f:#}");
    let v_end = f["platform_speed_at_end"].as_f64().unwrap();
    assert!(v_end < 1e-3, "platform still at {v_end} m/s after the hold");
    // the bag, with the Python mcap reader
    let b = bag_check(&bag);
    assert!(b["ok"].as_bool().unwrap(), "{b:#}");
    let st = b["statuses"].as_array().unwrap();
    assert!(
        st.iter().any(|s| s[1] == 1),
        "no RUNNING in the bag: {st:?}"
    );
    let last = st.last().expect("statuses");
    assert_eq!(last[1], 3, "last status {last}");
    assert!(last[2].as_str().unwrap().contains("platform1"), "{last}");
    let sup = read_json(&logs.join("supervisor_summary.json"));
    eprintln!(
        "realtime SIGKILL platform1: STOPPED {stop_ms:.0} ms (wall) after the kill (detected {:.0} ms after its last cmd_vel, {:.0} ms simulated), {} held steps, platform speed at the end {v_end:.2e} m/s; bag {} statuses, last: {}",
        sup["fault"]["detect_wall_s"].as_f64().unwrap() * 1e3,
        sup["fault"]["detect_sim_s"].as_f64().unwrap() * 1e3,
        f["held_steps"],
        st.len(),
        last[2]
    );
}

/// (4) A wrist sensor with a 40 N bias: the supervisor judges the LIVE internal wrench (24), which shows the
/// bias at once, so the team is stopped at step 0, before it moves and before the biased sensor can drive its
/// arm into the object (when the sim bridge judged the true internal force, the arm had pushed it to the limit
/// first and on to 3.48 N during the stop). The true internal force stays below the limit; the world never
/// leaves step 0; the run ends with the fault.
#[test]
fn internal_force_above_the_limit_stops_the_team_at_the_limit() {
    let _g = lock();
    let logs = log_dir("faults_force");
    let limit = 3.0;
    let mut team = two_arm_team(
        "lockstep",
        4.0,
        194,
        &logs,
        &[
            "-p",
            "world.sensor_bias:=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 40.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            "-p",
            "fault_hold_time:=0.5",
        ],
    );
    team.extra_args(
        "supervisor",
        &["-p", &format!("internal_force_limit:={limit:?}")],
    );
    team.start_all();
    let s = team.wait("sim_bridge", Duration::from_secs(120));
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    team.stop_all();
    let sum = read_json(&logs.join("sim_summary.json"));
    let sup = read_json(&logs.join("supervisor_summary.json"));
    let f = &sum["fault"];
    let reason = f["reason"].as_str().unwrap();
    assert!(reason.starts_with("internal force limit at arm"), "{f:#}");
    assert_eq!(sup["fault"]["reason"].as_str(), Some(reason), "{sup:#}");
    // stopped before RUNNING: the team never moved
    assert_eq!(sup["start_step"], serde_json::Value::Null, "{sup:#}");
    assert!(
        !sup["changes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["state"] == 1),
        "{sup:#}"
    );
    assert_eq!(sum["steps"], 0, "the world left step 0");
    // the oracle: the true internal force never reached the limit
    let peak = f["internal_forces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["peak_internal_force"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(peak < limit, "the true |f_int| reached {peak} N");
    eprintln!(
        "a 40 N sensor bias, limit {limit} N: the supervisor stopped the team at step {} before it moved ({reason}); true |f_int| at most {peak:.3} N",
        sup["fault"]["step"]
    );
}

/// (5) An arm whose ts differs from the sim bridge's (0.002 s vs 0.001 s) refuses to run (exit 2 naming `ts`),
/// and the sim bridge stops the team because that arm went silent. (The sim bridge itself refuses a `ts`
/// other than its world file's at start-up.)
#[test]
fn a_ts_differing_from_the_sim_bridges_is_refused_at_run_time() {
    let _g = lock();
    let logs = log_dir("faults_ts");
    let mut team = two_arm_team("lockstep", 2.0, 195, &logs, &["-p", "fault_hold_time:=0.5"]);
    team.extra_args("supervisor", &["-p", "stale_stop_timeout:=1.0"]);
    team.extra_args("arm1", &["-p", "ts:=0.002"]);
    team.start_all();
    let s = team.wait("arm1", Duration::from_secs(60));
    assert_eq!(code(s), Some(2), "arm1 {s}\n{}", logs_text(&logs));
    let log = team.log("arm1");
    assert!(
        log.contains("parameter 'ts'") && log.contains("differs from the sim bridge's"),
        "{log}"
    );
    let s = team.wait("sim_bridge", Duration::from_secs(30));
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    team.stop_all();
    let sum = read_json(&logs.join("sim_summary.json"));
    assert!(
        sum["fault"]["reason"].as_str().unwrap().contains("arm1"),
        "{:#}",
        sum["fault"]
    );
    eprintln!(
        "{}",
        log.lines().rev().find(|l| l.contains("'ts'")).unwrap_or("")
    );
}

fn run_node(bin: &str, args: &[&str], domain: u16) -> (Option<i32>, String) {
    let mut cmd = Command::new(bin_dir().join(bin));
    cmd.current_dir(workspace_root())
        .args(args)
        .stdin(Stdio::null());
    ros_env(&mut cmd, domain);
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("node");
    let t0 = Instant::now();
    while child.try_wait().expect("try_wait").is_none() {
        if t0.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let out = child.wait_with_output().expect("node");
            panic!(
                "{bin} {args:?} still running after 30 s (the bad input was accepted): {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("node");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout),
    )
}

/// (6) Bad files and command lines: exit 2 before running, naming the file, line or parameter and the reason.
#[test]
fn bad_urdf_yaml_and_command_lines_exit_2_naming_file_and_reason() {
    let _g = lock();
    let d = log_dir("faults_files");
    let base = [
        "--ros-args",
        "-r",
        "__ns:=/arm1",
        "--params-file",
        "params/arm.yaml",
        "--params-file",
        PARAMS,
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let run = |args: Vec<String>| {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        run_node("arm_node", &a, 196)
    };
    // the tip link exists but is not in the chain below the root link
    let (c, e) = run(with(&[
        "-p",
        "root_link:=left_lwr_base_link",
        "-p",
        "tip_link:=right_lwr_ee",
    ]));
    assert_eq!(c, Some(2), "{e}");
    assert!(
        e.contains("urdf/robot2.urdf") && e.contains("right_lwr_ee"),
        "{e}"
    );
    eprintln!("tip not in chain: {}", e.lines().last().unwrap_or(""));
    // a YAML value of the wrong type
    let y = d.join("wrong_type.yaml");
    std::fs::write(
        &y,
        "/arm1/arm:\n  ros__parameters:\n    impedance:\n      stiffness: \"soft\"\n",
    )
    .unwrap();
    let ys = y.display().to_string();
    let (c, e) = run(with(&["--params-file", &ys]));
    assert_eq!(c, Some(2), "{e}");
    assert!(
        e.contains("wrong_type.yaml") && e.contains("impedance.stiffness"),
        "{e}"
    );
    eprintln!("wrong type: {}", e.lines().last().unwrap_or(""));
    // malformed YAML: the file and the line
    let y = d.join("malformed.yaml");
    std::fs::write(
        &y,
        "/arm1/arm:\n  ros__parameters:\n    ts: [0.001\n    mode: lockstep\n",
    )
    .unwrap();
    let ys = y.display().to_string();
    let (c, e) = run(with(&["--params-file", &ys]));
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("malformed.yaml") && e.contains("line"), "{e}");
    eprintln!("malformed: {}", e.lines().last().unwrap_or(""));
    // a command-line value of the wrong type, and an unstable stiffness
    let (c, e) = run(with(&["-p", "ts:=fast"]));
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("ts"), "{e}");
    let (c, e) = run(with(&[
        "-p",
        "impedance.damping:=[200.0, 200.0, 200.0, 10.0, 10.0, 0.0]",
    ]));
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("no damping"), "{e}");
    eprintln!("unstable: {}", e.lines().last().unwrap_or(""));
    // the sim bridge: a world file with a wrong-typed value
    let w = d.join("world_bad.yaml");
    let good = std::fs::read_to_string(workspace_root().join("params/world_2arms.yaml")).unwrap();
    std::fs::write(&w, good.replacen("ts: 0.001", "ts: fast", 1)).unwrap();
    let ws = w.display().to_string();
    let (c, e) = run_node(
        "sim_bridge_node",
        &[
            "--ros-args",
            "--params-file",
            "params/sim_bridge.yaml",
            "--params-file",
            PARAMS,
            "-p",
            &format!("world_file:={ws}"),
        ],
        196,
    );
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("world_bad.yaml"), "{e}");
    eprintln!("bad world file: {}", e.lines().last().unwrap_or(""));
    // discovery the runtime cannot do (ROS 2 Jazzy's variables): refused, naming the variable
    for (var, value) in [
        ("ROS_STATIC_PEERS", "192.168.1.7"),
        ("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF"),
        ("ROS_AUTOMATIC_DISCOVERY_RANGE", "LAN"),
    ] {
        let mut cmd = Command::new(bin_dir().join("object_trajectory_node"));
        cmd.current_dir(workspace_root())
            .args(["--ros-args", "--params-file", PARAMS])
            .stdin(Stdio::null());
        ros_env(&mut cmd, 196);
        let out = cmd.env(var, value).output().expect("node");
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{var}={value}: {e}");
        assert!(e.contains(&format!("{var}='{value}'")), "{e}");
        eprintln!("{var}={value}: {}", e.lines().last().unwrap_or(""));
    }
}

/// (7) SIGKILL of the object trajectory in lockstep: the arms cannot compute the next step (no desired
/// twist), the sim bridge stops the team naming the trajectory first (longest silent), and the run ends with
/// the fault (exit 3). The recorder's bag of that run (SIGINT after the fault) ends STOPPED with that reason.
#[test]
fn sigkill_of_the_object_trajectory_in_lockstep_stops_the_team_naming_it() {
    let _g = lock();
    let logs = log_dir("faults_kill_trajectory");
    let domain = 197;
    let bag = logs.join("bag");
    let mut rec = recorder(
        &bag,
        &["/team/status", "/diagnostics"],
        domain,
        &logs.join("recorder.log"),
    );
    let mut team = two_arm_team(
        "lockstep",
        10.0,
        domain,
        &logs,
        &["-p", "fault_hold_time:=0.5"],
    );
    team.extra_args("supervisor", &["-p", "stale_stop_timeout:=0.5"]);
    team.start_all();
    wait_one_simulated_second(&team, &logs);
    let t_kill = Instant::now();
    team.kill("object_trajectory");
    let stop_ms = wait_safe_stop(&team, &logs, t_kill);
    let s = team.wait("sim_bridge", Duration::from_secs(20));
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    team.stop_all();
    let _ = Command::new("kill")
        .args(["-INT", &rec.child.id().to_string()])
        .status();
    assert!(rec.wait(Duration::from_secs(20)).success());
    let sum = read_json(&logs.join("sim_summary.json"));
    let reason = sum["fault"]["reason"].as_str().unwrap().to_string();
    let stale = reason.split("stale inputs").nth(1).unwrap_or("");
    let first = stale.split("; ").next().unwrap_or("");
    assert!(
        first.contains("object_trajectory (/object/desired_twist) silent"),
        "{reason}"
    );
    let b = bag_check(&bag);
    let st = b["statuses"].as_array().unwrap();
    let last = st.last().expect("statuses");
    assert_eq!(last[1], 3, "last status {last}");
    assert!(
        last[2].as_str().unwrap().contains("object_trajectory"),
        "{last}"
    );
    eprintln!(
        "lockstep SIGKILL object_trajectory: STOPPED {stop_ms:.0} ms (wall) after the kill, at step {}; {reason}",
        sum["fault"]["step"]
    );
}

/// (7) A force spike on one wrist sensor in realtime (`fault_injection.wrench_spike`: +100 N along x on arm1's
/// measured force for 20 ms, 1 s after t_s; a struck or glitching sensor): the live internal wrench (24)
/// shows it at once, the supervisor stops the team on the force limit, and the controlled stop protects the
/// object: the true internal force (the sim bridge's oracle; the spike never touched the world) stays below
/// the limit, before and after the stop. A run that the machine stopped by itself before the spike (a stall
/// past the realtime silence bound) tested nothing and is run once more.
#[test]
fn a_force_spike_on_one_sensor_in_realtime_stops_the_team_and_the_true_force_stays_low() {
    let _g = lock();
    let limit = 40.0;
    let run = |name: &str| {
        let logs = log_dir(name);
        let mut team = two_arm_team(
            "realtime",
            30.0,
            198,
            &logs,
            &[
                "-p",
                "fault_injection.wrench_spike.arm:=arm1",
                "-p",
                "fault_injection.wrench_spike.start:=1.0",
                "-p",
                "fault_injection.wrench_spike.duration:=0.02",
                "-p",
                "fault_injection.wrench_spike.force:=[100.0, 0.0, 0.0]",
                "-p",
                "fault_hold_time:=0.5",
            ],
        );
        // about the stop, not the start gate (a loaded CI machine may not reach 90 % on time)
        team.extra_args(
            "supervisor",
            &[
                "-p",
                "start_min_on_time_share:=0.0",
                "-p",
                &format!("internal_force_limit:={limit:?}"),
            ],
        );
        team.start_all();
        let s = team.wait("sim_bridge", Duration::from_secs(120));
        team.stop_all();
        (logs, s)
    };
    let (mut logs, mut s) = run("faults_spike");
    let reason_of = |logs: &Path| {
        read_json(&logs.join("sim_summary.json"))["fault"]["reason"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    if !reason_of(&logs).starts_with("internal force limit at arm") {
        eprintln!(
            "force spike: the team stopped otherwise ({}), run again",
            reason_of(&logs)
        );
        (logs, s) = run("faults_spike_again");
    }
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    let sum = read_json(&logs.join("sim_summary.json"));
    let sup = read_json(&logs.join("supervisor_summary.json"));
    let f = &sum["fault"];
    let reason = f["reason"].as_str().unwrap();
    assert!(reason.starts_with("internal force limit at arm1"), "{f:#}");
    assert!(
        team_log_contains(&logs, "sim_bridge", "fault injection: a spike"),
        "{}",
        logs_text(&logs)
    );
    // the stop came from the spike: at or after its first step (t_s + 1 s)
    let spike_step = sup["start_step"].as_i64().unwrap() + 1000;
    let stop_step = sup["fault"]["step"].as_i64().unwrap();
    assert!(
        stop_step >= spike_step,
        "stopped at step {stop_step} before the spike at {spike_step}: {sup:#}"
    );
    let forces = f["internal_forces"].as_array().unwrap();
    let max = |k: &str| {
        forces
            .iter()
            .map(|a| a[k].as_f64().unwrap_or(0.0))
            .fold(0.0, f64::max)
    };
    let (at, after) = (
        max("internal_force_at_stop"),
        max("peak_internal_force_after_stop"),
    );
    eprintln!(
        "force spike of 100 N on arm1's sensor: stopped at step {stop_step} ({} steps after the spike began: {reason}); true |f_int| {at:.2} N at the stop, peak {after:.2} N after it (limit {limit} N)",
        stop_step - spike_step
    );
    assert!(
        at < limit && after < limit,
        "true |f_int| {at} N at the stop, {after} N after it"
    );
}

/// Whether the log of `name` in `logs` contains `text`.
fn team_log_contains(logs: &Path, name: &str, text: &str) -> bool {
    std::fs::read_to_string(logs.join(format!("{name}.log"))).is_ok_and(|l| l.contains(text))
}

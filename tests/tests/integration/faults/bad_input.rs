//! Bad input changes nothing or is refused: bad packets and refused parameter sets in a lockstep run,
//! an arm whose `ts` differs, bad URDF/YAML/command lines and discovery settings (exit 2).

use super::*;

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

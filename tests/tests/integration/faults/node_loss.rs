//! A node lost (SIGKILL): the team stops naming it, the bag ends with the reason, only an explicit
//! resume restarts it.

use super::*;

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
    // A run that the team stopped by itself before the kill tested nothing: it is run once more, and why
    // is printed. (Seen in a clean-clone CI run, 2026-12-22: this process shape's supervisor heard no
    // input at all for 0.5 s, 1.3 s into the motion and 1.2 s before the kill, while the sim bridge and
    // the coordinator kept running; not understood, see the README's known limitations of the process
    // shape in realtime.)
    let run = |name: &str| {
        let logs = log_dir(name);
        let domain = 193;
        let bag = logs.join("bag");
        let rec = recorder(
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
        (logs, bag, rec, team)
    };
    let (mut logs, mut bag, mut rec, mut team) = run("faults_kill_coordinator");
    if let Some(l) = team
        .log("supervisor")
        .lines()
        .find(|l| l.contains("STOPPED at step"))
    {
        eprintln!("realtime SIGKILL platform1: the team stopped before the kill, run again: {l}");
        team.stop_all();
        rec.stop();
        (logs, bag, rec, team) = run("faults_kill_coordinator_again");
    }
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

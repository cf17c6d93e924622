//! The controlled stop (the supervisor's force limit on the live internal wrench, `coop_control::controlled_stop`,
//! the sim bridge's side in `stop`): the paper's biased team is stopped by the internal-force limit while it moves; the object decelerates along its path, the base
//! coordinators ramp their cmd_vel down, every arm's impedance keeps running until the team is at rest,
//! and only then are the references held. The internal force after the stop never exceeds its value at
//! the stop (true grasp wrenches, the sim bridge's `fault.internal_forces`). Lockstep in the team shape:
//! deterministic, one process. A force spike on one sensor: the rise of the true force after its stop is the
//! spike's own push through the arm's impedance, the same without any stop. In realtime, a base coordinator
//! killed while its platform moves: the supervisor stands in for it (`coop_supervisor_node::stand_in`).
//! ROS domains 176-178.

use std::process::Command;
use std::time::Duration;

use crate::common::{
    bin_dir, log_dir, logged, logs_text, read_json, ComposedTeam, WRENCH_SPIKE_ON_ARM1,
};
use coop_test_support::{ros_env, workspace_root};

/// Largest rise of an arm's |f_int| after the stop over its value at the stop, N: a step of the world's
/// motion at the stop (the world's true wrenches carry no sensor noise).
const RISE_TOLERANCE_N: f64 = 0.05;

/// Runs `params` in lockstep in the team shape for `duration` s on `domain` (team.sh options `extra`, the
/// sim bridge's parameters `sim`) and returns the sim bridge's summary.
fn lockstep_team(
    name: &str,
    params: &str,
    duration: &str,
    domain: u16,
    extra: &[&str],
    sim: &[&str],
) -> (std::path::PathBuf, serde_json::Value) {
    let logs = log_dir(name);
    let root = workspace_root();
    let mut cmd = Command::new("bash");
    cmd.current_dir(&root)
        .arg(root.join("launch_scripts/team.sh"))
        .args(["--shape", "team", "--params", params])
        .args(["--mode", "lockstep", "--duration", duration])
        .arg("--log-dir")
        .arg(&logs)
        .args(["--timeout", "240"])
        .args(extra)
        .arg("--")
        .args(sim)
        .env("COOP_BIN_DIR", bin_dir());
    ros_env(&mut cmd, domain);
    let _ = logged(
        cmd,
        &format!("team.sh --shape team ({name})"),
        &logs.join("team.sh.log"),
    )
    .wait(Duration::from_secs(240));
    let sum = read_json(&logs.join("sim_summary.json"));
    (logs, sum)
}

#[test]
fn a_force_limit_stop_decelerates_to_rest_without_raising_the_internal_force() {
    let (logs, sum) = lockstep_team(
        "controlled_stop",
        "params/paper_biased.yaml",
        "8.0",
        176,
        // the supervisor judges the live internal wrench (24) of the internal wrench node; the biased
        // team's passes 4 N mid-loop, at about 0.07 m/s
        &["--supervisor-param", "internal_force_limit:=4.0"],
        &["-p", "fault_hold_time:=0.5"],
    );
    let f = &sum["fault"];
    let reason = f["reason"].as_str().unwrap_or("");
    assert!(
        reason.starts_with("internal force limit at "),
        "{f:#}\n{}",
        logs_text(&logs)
    );
    let ts = sum["ts"].as_f64().unwrap();
    let stop = f["step"].as_u64().unwrap();
    let hold = f["hold_step"].as_u64().expect("the controlled stop held");
    let to_rest = (hold - stop) as f64 * ts;
    assert!(
        to_rest < 1.0,
        "at rest {to_rest:.3} s after the stop (the object's stop takes 0.4 s)"
    );
    let mut lines = vec![];
    for a in f["internal_forces"].as_array().unwrap() {
        let at = a["internal_force_at_stop"].as_f64().unwrap();
        let after = a["peak_internal_force_after_stop"].as_f64().unwrap();
        lines.push(format!("{} {at:.3} -> {after:.3} N", a["arm"]));
        assert!(
            after <= at + RISE_TOLERANCE_N,
            "{}: |f_int| rose from {at:.3} N at the stop to {after:.3} N",
            a["arm"]
        );
    }
    // lockstep: the world is frozen at the hold, which comes once every platform is slower than the
    // sim bridge's REST_LINEAR_SPEED (5 mm/s) with the desired twist zero
    let v_end = f["platform_speed_at_end"].as_f64().unwrap();
    assert!(v_end < 5e-3, "held with the platforms at {v_end} m/s");
    eprintln!(
        "controlled stop at t = {:.3} s, at rest and held {to_rest:.3} s later; |f_int| at the stop -> largest after: {}",
        stop as f64 * ts,
        lines.join(", ")
    );
}

/// A 100 N spike for 20 ms on arm1's measured force, 1 s after t_s (`fault_injection.wrench_spike`; the
/// world's true forces untouched): the supervisor stops the team on the live internal wrench at once, yet
/// the true internal force goes on rising after the stop, because arm1's impedance (28) answers the 20 ms
/// of false force with a motion that outlasts it. The same run without any limit (no stop) shows that the
/// rise is the spike's: with the stop, no arm's true force after it exceeds the peak it reaches without.
#[test]
fn a_force_spike_stop_adds_nothing_to_the_spikes_own_push() {
    let spike = WRENCH_SPIKE_ON_ARM1;
    let params = "params/team_2arms.yaml";
    let (logs, stopped) = lockstep_team("spike_stop", params, "3.0", 177, &[], &spike);
    let f = &stopped["fault"];
    assert!(
        f["reason"]
            .as_str()
            .unwrap_or("")
            .starts_with("internal force limit at "),
        "{f:#}\n{}",
        logs_text(&logs)
    );
    let (logs_free, free) = lockstep_team(
        "spike_no_stop",
        params,
        "3.0",
        177,
        &[
            "--supervisor-param",
            "internal_force_limit:=0.0",
            "--supervisor-param",
            "internal_torque_limit:=0.0",
        ],
        &spike,
    );
    assert_eq!(
        free["stop_reason"],
        "duration reached",
        "{}",
        logs_text(&logs_free)
    );
    let peaks_free = free["internal_forces"]["peak_force_n"].as_array().unwrap();
    let mut lines = vec![];
    for (i, a) in f["internal_forces"].as_array().unwrap().iter().enumerate() {
        let at = a["internal_force_at_stop"].as_f64().unwrap();
        let after = a["peak_internal_force_after_stop"].as_f64().unwrap();
        let without = peaks_free[i].as_f64().unwrap();
        lines.push(format!(
            "{} {at:.3} -> {after:.3} N (without a stop: peak {without:.3} N)",
            a["arm"]
        ));
        assert!(
            after <= without + RISE_TOLERANCE_N,
            "{}: {after:.3} N after the stop, {without:.3} N at most without one",
            a["arm"]
        );
    }
    eprintln!(
        "force spike, lockstep: |f_int| at the stop -> largest after: {}",
        lines.join(", ")
    );
}

/// Largest rise of an arm's true |f_int| after the stop of a killed coordinator over its value at the
/// stop, N: the noise (three sigma of the sensors' 0.1 N, as `stop_latency::FORCE_NOISE`) plus a margin
/// for a loaded machine. Measured on the 2-core VM: +0.005 to +0.26 N (arm2 the largest), without the
/// stand-in +3.2 to +10.7 N (the supervisor of commit f3e14a0, three runs).
const STAND_IN_RISE_N: f64 = 0.5;

/// Realtime, the paper's team in one container with platform1's base coordinator apart (`team.sh --apart
/// platform1`), SIGKILL of that coordinator once the figure eight cruises: the supervisor stops the team
/// on its silence (0.3 s) and stands in for it, ramping its platform's last cmd_vel to zero over the
/// object's stop and publishing the compensation (33) of that ramp to its arms, as the coordinator's own
/// ramp would: the true internal force after the stop stays at its value at the stop, at every arm.
/// Without the stand-in the orphaned platform ran on to the hardware's 0.5 s command timeout while the
/// other stopped: 2.3-7.9 N at the stop, 10.5-13.4 N after it (three runs). With the cmd_vel ramp alone
/// (no compensation) the orphan's arms, held on their stale compensation, still rose +0.2 to +2.8 N.
#[test]
fn in_realtime_a_killed_coordinators_platform_is_ramped_down_by_the_supervisor() {
    let logs = log_dir("stand_in");
    let mut team = ComposedTeam::start("params/paper_unbiased.yaml", 178, &logs, &["platform1"]);
    team.wait_running();
    // the figure eight cruises 1 s after its start (0.075 m/s)
    std::thread::sleep(Duration::from_millis(2500));
    let pid = team.pid("platform1");
    let killed = Command::new("kill")
        .args(["-KILL", &pid.to_string()])
        .status()
        .unwrap();
    assert!(killed.success(), "kill {pid}");
    let _ = team.proc.wait_exit(Duration::from_secs(60));
    let sum = read_json(&logs.join("sim_summary.json"));
    let f = &sum["fault"];
    let reason = f["reason"].as_str().unwrap_or("");
    assert!(
        reason.contains("platform1 base coordinator (/platform1/cmd_vel) silent"),
        "{f:#}\n{}",
        logs_text(&logs)
    );
    let text = team.log();
    let stood_in = text
        .lines()
        .find(|l| l.contains("the supervisor stands in on /platform1/cmd_vel"))
        .unwrap_or_else(|| panic!("no stand-in for platform1\n{}", logs_text(&logs)));
    let mut lines = vec![];
    for a in f["internal_forces"].as_array().unwrap() {
        let at = a["internal_force_at_stop"].as_f64().unwrap();
        let after = a["peak_internal_force_after_stop"].as_f64().unwrap();
        let arm = a["arm"].as_str().unwrap();
        lines.push(format!("{arm} {at:.3} -> {after:.3} N"));
        assert!(
            after <= at + STAND_IN_RISE_N,
            "{arm}: |f_int| rose from {at:.3} N at the stop to {after:.3} N\n{stood_in}"
        );
    }
    let v_end = f["platform_speed_at_end"].as_f64().unwrap();
    assert!(
        v_end < 1e-3,
        "a platform still at {v_end} m/s after the hold"
    );
    eprintln!(
        "realtime SIGKILL of platform1's coordinator: {reason}; |f_int| at the stop -> largest after: {}",
        lines.join(", ")
    );
}

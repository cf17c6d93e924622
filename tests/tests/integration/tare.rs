//! The wrist sensor's tare (`coop_control::tare`, the arm node's `tare.*` parameters and its `~/tare`
//! service): a sensor with an offset, the paper's two-arm team. Untared, the offset drives the arm's
//! impedance into the object: the TRUE internal force (the sim bridge's oracle) holds about half the
//! offset, while the measured wrenches balance and look harmless. Tared, the true force is the unbiased
//! run's, and the live internal wrench (which subtracts the offset the arm publishes on
//! `/{arm}/sensor_offset`) agrees with the truth.

use super::common::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// arm2's sensor offset in the world (sensor frame, N): what a JR3 reads before it is tared. Along sensor
/// y: on this team the grasp line (both grippers' end-effector and sensor y axes are the object's y), so
/// the offset squeezes the object.
const BIAS_Y: f64 = 6.0;
const SENSOR_BIAS: &str =
    "world.sensor_bias:=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 0.0]";

/// params/team_2arms.yaml with `lines` added to arm2's parameters, written into `logs`.
fn params_with_arm2(logs: &Path, lines: &[&str]) -> PathBuf {
    let text = std::fs::read_to_string(workspace_root().join("params/team_2arms.yaml")).unwrap();
    let head = "/arm2/arm:\n  ros__parameters:\n";
    assert!(
        text.contains(head),
        "params/team_2arms.yaml has no {head:?}"
    );
    let extra: String = lines.iter().map(|l| format!("    {l}\n")).collect();
    let file = logs.join("team_2arms_tare.yaml");
    std::fs::create_dir_all(logs).unwrap();
    std::fs::write(&file, text.replacen(head, &format!("{head}{extra}"), 1)).unwrap();
    file
}

/// The oracle's true |f_int| peak of any arm per 0.1 s window of the run (the sim summary's).
fn window_peaks(sum: &serde_json::Value) -> Vec<f64> {
    sum["internal_forces"]["window_peak_force_n"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The largest true |f_int| of any arm in the last `secs` of the run (the oracle's 0.1 s window peaks).
fn true_force_at_the_end(sum: &serde_json::Value, secs: f64) -> f64 {
    let w = window_peaks(sum);
    let n = (secs / 0.1).round() as usize;
    w[w.len().saturating_sub(n)..]
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

/// The second force component (y) of the offset arm2 logged for its tare number `n`.
fn logged_offset_y(log: &str, n: u32) -> Option<f64> {
    let key = format!("sensor tare {n} done: offset (");
    let rest = &log[log.find(&key)? + key.len()..];
    rest.split(',').nth(1)?.trim().parse().ok()
}

/// A lockstep run of the two-arm team (team shape), arm2's sensor offset on or off; (sim summary, internal
/// wrench summary, the container's log).
fn lockstep_run(
    name: &str,
    domain: u16,
    biased: bool,
    arm2: &[&str],
) -> (serde_json::Value, serde_json::Value, String) {
    let logs = log_dir(name);
    let params = params_with_arm2(&logs, arm2);
    let mut options = vec!["--shape", "team"];
    if biased {
        options.extend(["--", "-p", SENSOR_BIAS]);
    }
    let mut p = team_with(
        params.to_str().unwrap(),
        "lockstep",
        5.0,
        domain,
        &logs,
        &[],
        &options,
    );
    let s = p.wait(Duration::from_secs(240));
    assert!(s.success(), "team.sh: {s}\n{}", logs_text(&logs));
    (
        read_json(&logs.join("sim_summary.json")),
        read_json(&logs.join("internal_wrench_summary.json")),
        std::fs::read_to_string(logs.join("team.log")).unwrap_or_default(),
    )
}

/// The largest mean smoothed |f_int| of any arm the live internal wrench node measured over the run.
fn live_mean(live: &serde_json::Value) -> f64 {
    live["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["mean_internal_force_smoothed"].as_f64().unwrap())
        .fold(0.0, f64::max)
}

/// `tare.at_start`: arm2 tares on its first 200 steps, holding its impedance on the expected reading
/// meanwhile (the object held at rest: the zero is the weight share its gravity compensation assumes), and
/// applies the offset at once. It finds the world's 6 N. The true internal force at the end falls from the
/// untared run's squeeze (about half the offset) to below half of it. It does not reach the unbiased run's:
/// taring a closed grasp also takes in whatever the real static load differs from the compensation model
/// by (here the paper's no-squeeze split (25) assigns each of two arms a torque of rho x m g / 2, about
/// 2 N m, that the real grasps do not carry), and the unbiased run's impedances relax that difference
/// while the tared one holds it. A tare with the gripper open does not have this price.
#[test]
fn tare_at_start_takes_the_sensor_offset_away_and_the_live_internal_wrench_follows() {
    let (clean, clean_live, _) = lockstep_run("tare_unbiased", 174, false, &[]);
    let (biased, biased_live, _) = lockstep_run("tare_none", 175, true, &[]);
    let (tared, tared_live, log) =
        lockstep_run("tare_at_start", 176, true, &["tare.at_start: true"]);
    let f_clean = true_force_at_the_end(&clean, 1.0);
    let f_biased = true_force_at_the_end(&biased, 1.0);
    let f_tared = true_force_at_the_end(&tared, 1.0);
    let off = logged_offset_y(&log, 1).unwrap_or_else(|| panic!("arm2 logged no tare\n{log}"));
    let (l_clean, l_biased, l_tared) = (
        live_mean(&clean_live),
        live_mean(&biased_live),
        live_mean(&tared_live),
    );
    eprintln!(
        "sensor offset {BIAS_Y} N on arm2: true |f_int| in the last second {f_clean:.3} N unbiased, \
         {f_biased:.3} N untared, {f_tared:.3} N tared (offset found {off:.3} N); live mean |f_int| \
         {l_clean:.3}, {l_biased:.3}, {l_tared:.3} N"
    );
    assert!((off - BIAS_Y).abs() < 0.3, "offset found {off} N");
    assert!(
        f_biased > f_clean + 2.0,
        "untared: {f_biased} N, unbiased {f_clean} N"
    );
    assert!(
        f_tared < 0.5 * f_biased,
        "tared: {f_tared} N, untared {f_biased} N"
    );
    // the untared offset balances the measured wrenches: the live value hides the squeeze; tared, the
    // live value (the published offset subtracted) is the true level, not the offset's internal part
    assert!(
        l_biased < 0.5 * f_biased,
        "untared live {l_biased} N vs true {f_biased} N"
    );
    assert!(
        (l_tared - f_tared).abs() < 0.5,
        "tared live {l_tared} N vs true {f_tared} N"
    );
}

/// The step at which arm2 logged its tare number `n` done.
fn logged_tare_step(log: &str, n: u32) -> Option<u64> {
    let key = format!(": sensor tare {n} done");
    let before = &log[..log.find(&key)?];
    before.rsplit("step ").next()?.trim().parse().ok()
}

/// In realtime, `ros2 service call /arm2/arm/tare std_srvs/srv/Trigger` (an rclpy client) while the team
/// holds the object: the service answers at once, arm2 tares on the next 200 steps and blends the offset
/// in. By then the team's impedances have turned about half the 6 N offset into a real squeeze of the
/// object, which no sensor can tell from an offset: the tare finds the other half and the true internal
/// force falls from about 3 N to about 1.5 N (a tare under load removes what the impedances have not yet
/// made real; the true zero needs the gripper open). A run the machine stopped by itself (a stall past the
/// realtime silence bound on a loaded machine) tested nothing and is run once more.
#[test]
fn in_realtime_a_call_of_the_tare_service_takes_the_offset_away_while_the_team_moves() {
    let domain = 185;
    let run = |name: &str| {
        let logs = log_dir(name);
        let params = params_with_arm2(&logs, &[]);
        let mut p = team_with(
            params.to_str().unwrap(),
            "realtime",
            14.0,
            domain,
            &logs,
            &[],
            &[
                "--shape",
                "team",
                "--supervisor-param",
                "start_min_on_time_share:=0.0",
                "--",
                "-p",
                SENSOR_BIAS,
            ],
        );
        let out = python(
            "tare_call.py",
            &[
                "--service",
                "/arm2/arm/tare",
                // 3 s after the service appeared: the team has run a second or more by then, and a
                // loaded machine's slow discovery still leaves the blend and a last second in the 14 s
                "--after",
                "3.0",
                "--timeout",
                "60",
            ],
            domain,
        )
        .output()
        .expect("tare_call.py");
        let s = p.wait(Duration::from_secs(120));
        (logs, s, out)
    };
    let (mut logs, mut s, mut out) = run("tare_service");
    if !s.success() {
        eprintln!("tare service: the team stopped ({s}), run again");
        (logs, s, out) = run("tare_service_again");
    }
    let log = std::fs::read_to_string(logs.join("team.log")).unwrap_or_default();
    assert!(s.success(), "team.sh: {s}\n{}", logs_text(&logs));
    let call = json_out(&out, "tare_call.py");
    assert_eq!(call["ok"], true, "{call}\n{}", logs_text(&logs));
    assert_eq!(call["success"], true, "{call}");
    assert!(
        call["message"]
            .as_str()
            .unwrap()
            .starts_with("tare requested"),
        "{call}"
    );
    assert!(
        log.contains("~/tare: taring the sensor over the next 200 steps"),
        "{log}"
    );
    let off = logged_offset_y(&log, 1).unwrap_or_else(|| panic!("arm2 logged no tare\n{log}"));
    let k = logged_tare_step(&log, 1).unwrap() as usize;
    let sum = read_json(&logs.join("sim_summary.json"));
    let w = window_peaks(&sum);
    // the second before the tare began (its 200 samples), in 0.1 s windows; the run's last second
    let start = (k - 200) / 100;
    assert!(
        (15..w.len() - 15).contains(&start),
        "the tare at step {k} leaves no second before it or after its blend"
    );
    let before = w[start - 10..start].iter().copied().fold(0.0, f64::max);
    let f_end = true_force_at_the_end(&sum, 1.0);
    eprintln!(
        "tare by service call (answered in {:.3} s), done at step {k}: offset found {off:.3} N; true |f_int| \
         {before:.3} N in the second before, {f_end:.3} N in the run's last",
        call["answered_in_s"].as_f64().unwrap_or(f64::NAN)
    );
    assert!(
        (0.3 * BIAS_Y..0.8 * BIAS_Y).contains(&off),
        "offset found {off} N: about half the {BIAS_Y} N offset is a real squeeze by now"
    );
    assert!(before > 2.0, "before the tare: {before} N");
    assert!(
        f_end < before - 0.8,
        "after the tare: {f_end} N, before {before} N"
    );
}

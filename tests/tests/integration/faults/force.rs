//! The force limit judged on the live internal wrench (24): a biased wrist sensor stops the team before it
//! moves; a force spike on one sensor in realtime stops it while the true force stays low.

use super::*;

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

/// (8) A force spike on one wrist sensor in realtime (`fault_injection.wrench_spike`: +100 N along x on arm1's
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
        let mut team = two_arm_team("realtime", 30.0, 198, &logs, &WRENCH_SPIKE_ON_ARM1);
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
        let sim_log = team.log("sim_bridge");
        team.stop_all();
        (logs, s, sim_log)
    };
    let (mut logs, mut s, mut sim_log) = run("faults_spike");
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
        (logs, s, sim_log) = run("faults_spike_again");
    }
    assert_eq!(code(s), Some(3), "sim bridge {s}\n{}", logs_text(&logs));
    let sum = read_json(&logs.join("sim_summary.json"));
    let sup = read_json(&logs.join("supervisor_summary.json"));
    let f = &sum["fault"];
    let reason = f["reason"].as_str().unwrap();
    assert!(reason.starts_with("internal force limit at arm1"), "{f:#}");
    assert!(
        sim_log.contains("fault injection: a spike"),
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

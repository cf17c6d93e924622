//! A bag recorded from outside the team, over DDS, says exactly what it lacks (issue 20): the process shape
//! in realtime (`team.sh --record`: a recorder_node process, stopped after the team), the recorder frozen by
//! SIGSTOP for 2 s mid-run so that samples are lost for real. Checked against references the recorder
//! does not compute: the team's processes count their publishes and what of them went on DDS
//! (`COOP_PUBLISHED_REPORT`), the bag's messages are counted by the Python mcap reader, and the sim
//! bridge's summary counts its steps.
//! ROS domain 184, one team at a time (common::SERIAL).

use crate::common::*;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The recorder_node process writing `bag` (its `output:=` names the test's own folder).
fn recorder_pid(bag: &Path, timeout: Duration) -> Option<u32> {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        let out = Command::new("pgrep")
            .args(["-f", &format!("recorder_node.*output:={}", bag.display())])
            .output()
            .expect("pgrep");
        if let Some(pid) = String::from_utf8_lossy(&out.stdout)
            .split_whitespace()
            .next()
        {
            return pid.parse().ok();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

/// How long the recorder is frozen: 2000 samples of each 1 kHz topic, far more than a writer's history
/// (64) and the recorder's socket buffers hold (measured: a 0.4 s freeze was sometimes repaired in full).
const FROZEN: Duration = Duration::from_secs(2);

fn signal(pid: u32, sig: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{sig}"), &pid.to_string()])
        .status()
        .expect("kill")
        .success();
    assert!(ok, "kill -{sig} {pid}");
}

#[test]
fn a_realtime_process_shape_bag_counts_what_it_lacks_exactly() {
    let _g = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let logs = log_dir("record_realtime");
    let bag = logs.join("bag");
    let bag_arg = bag.display().to_string();
    let mut team = team_with(
        "params/team_2arms.yaml",
        "realtime",
        5.0,
        184,
        &logs,
        &[],
        // about the bag's counts, not the start gate: on a slow hour of the 2-core VM the process shape
        // did not reach the gate's 90 % on time and the team never started
        &[
            "--shape",
            "process",
            "--record",
            &bag_arg,
            "--supervisor-param",
            "start_min_on_time_share:=0.0",
        ],
    );
    let pid = recorder_pid(&bag, Duration::from_secs(60))
        .unwrap_or_else(|| panic!("no recorder process\n{}", logs_text(&logs)));
    // frozen once the team runs: every writer goes on publishing meanwhile
    let t0 = Instant::now();
    while !std::fs::read_to_string(logs.join("sim_bridge.log"))
        .unwrap_or_default()
        .contains("RUNNING at step")
    {
        assert!(
            t0.elapsed() < Duration::from_secs(90),
            "the team never started\n{}",
            logs_text(&logs)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    signal(pid, "STOP");
    std::thread::sleep(FROZEN);
    signal(pid, "CONT");
    // the run's end is the team's business (in realtime a frozen reader may well stop it); what is
    // judged is what the bag says of itself
    team.wait(Duration::from_secs(180));
    let summary = read_json(&logs.join("record_summary.json"));
    let sim = read_json(&logs.join("sim_summary.json"));
    let bag_counts = {
        let out = Command::new(venv_python())
            .arg(workspace_root().join("tests/python/faults_bag_check.py"))
            .arg(&bag)
            .output()
            .expect("bag check");
        let v: serde_json::Value =
            serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim())
                .unwrap_or_else(|e| panic!("bag check output: {e}\n{}", logs_text(&logs)));
        assert_eq!(v["ok"], true, "{v}");
        v["counts"].clone()
    };
    let topics = summary["topics"].as_array().expect("topics");
    let topic = |name: &str| {
        topics
            .iter()
            .find(|t| t["topic"] == name)
            .unwrap_or_else(|| panic!("{name} not recorded: {summary:#}"))
    };
    let n = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k}: {v}"));
    let mut missing = 0;
    for t in topics {
        let name = t["topic"].as_str().unwrap();
        // the bag holds what the summary says (another reader's count)
        assert_eq!(
            bag_counts[name].as_u64().unwrap_or(0),
            n(t, "in_bag"),
            "{name}: the mcap reader's count"
        );
        let sent = n(t, "published") - n(t, "never_sent");
        assert_eq!(
            n(t, "missing"),
            sent.saturating_sub(n(t, "in_bag")),
            "{name}: {t}"
        );
        if t["published_by"] == "publishers" {
            assert!(n(t, "in_bag") <= sent, "{name}: {t}");
            missing += n(t, "missing");
        }
    }
    // the team's own topics are counted by their publishers, not from sequence numbers
    for name in [
        "/clock",
        "/object/pose",
        "/arm1/joint_states",
        "/arm1/wrench",
        "/arm1/joint_reference",
        "/platform1/cmd_vel",
        "/object/desired_pose",
        "/team/status",
    ] {
        assert_eq!(
            topic(name)["published_by"],
            "publishers",
            "{name}: {summary:#}"
        );
    }
    // the sim bridge publishes /object/pose once per step (its `steps` counts step 0) and once per
    // resend (none in realtime)
    assert_eq!(n(&sim, "resends"), 0);
    assert_eq!(
        n(topic("/object/pose"), "published"),
        n(&sim, "steps"),
        "/object/pose published against the sim's steps: {sim:#}"
    );
    assert!(
        missing > 0,
        "a recorder frozen for {FROZEN:?} in a 1 kHz team lost nothing? {summary:#}"
    );
    eprintln!(
        "realtime process shape, recorder frozen {FROZEN:?}: {} messages in the bag, {missing} missing (counted by the publishers); sim {} steps, stop: {}",
        n(&summary, "messages"),
        n(&sim, "steps"),
        sim["stop_reason"]
    );
}

//! Faults, bad input and safety (issue 8), provoked for real: bad packets from an rclpy injector on the team's
//! topics, refused `ros2 param set`s, SIGKILLed nodes (restarted, resumed only by /team/resume), a biased
//! wrist sensor that drives the internal force over the limit, a node whose `ts` differs from the sim
//! bridge's, bad URDF/YAML/command lines. The team runs as separate processes (common::Team), not through
//! team.sh (which stops everyone when one node ends). ROS domains 190-199, one team at a time.
//! By fault kind: [`bad_input`] (bad packets, refused sets, a wrong `ts`, bad files and environment),
//! [`node_loss`] (SIGKILLed nodes), [`force`] (a biased and a spiking wrist sensor); the team helpers here.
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

fn diag_count(d: &serde_json::Value, node: &str, key: &str) -> u64 {
    d[node][key]
        .as_str()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("diagnostics of {node} have no '{key}': {:#}", d[node]))
}

mod bad_input;
mod force;
mod node_loss;

//! Helpers of the system tests: the built node binaries, the team started by launch_scripts/team.sh in a
//! process group of its own (killed on timeout or drop), the run's summaries, the rclpy venv.

#![allow(dead_code)]

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One team at a time on this 2-core machine (each test still has its own ROS domain).
pub static SERIAL: Mutex<()> = Mutex::new(());

pub const BINARIES: [&str; 5] = [
    "sim_bridge_node",
    "arm_node",
    "base_coordinator_node",
    "object_trajectory_node",
    "internal_wrench_node",
];

pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("workspace root")
}

/// Directory holding all five node binaries: `$COOP_BIN_DIR`, else the profile directory of this test
/// binary (`<target>/<profile>/deps/..`), else `<target>/release`. Fails with what is missing.
pub fn bin_dir() -> PathBuf {
    let mut candidates = vec![];
    if let Some(d) = std::env::var_os("COOP_BIN_DIR") {
        candidates.push(PathBuf::from(d));
    }
    let exe = std::env::current_exe().expect("test exe");
    if let Some(profile) = exe.parent().and_then(Path::parent) {
        candidates.push(profile.to_path_buf());
        if let Some(target) = profile.parent() {
            candidates.push(target.join("release"));
        }
    }
    for c in &candidates {
        if BINARIES.iter().all(|b| c.join(b).is_file()) {
            return c.clone();
        }
    }
    panic!(
        "the node binaries {BINARIES:?} are not all built in any of {candidates:?}: run `cargo build --release --bins` (same CARGO_TARGET_DIR) first, or set COOP_BIN_DIR"
    );
}

/// The venv's python; fails (never skips) when it is missing.
pub fn venv_python() -> PathBuf {
    let venv = std::env::var_os("COOP_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join(".venv"));
    let py = venv.join("bin/python");
    assert!(
        py.exists(),
        "the Python venv with rclpy is missing at {} (set COOP_VENV or run .ci/setup_venv.sh)",
        py.display()
    );
    py
}

pub fn ros_env(cmd: &mut Command, domain: u16) {
    cmd.env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .env_remove("ROS_LOCALHOST_ONLY");
}

/// A fresh log directory for one run.
pub fn log_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("coop_system_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("log dir");
    d
}

/// A child in its own process group, killed (group-wide) on drop.
pub struct Group {
    pub child: Child,
    pub what: String,
}

impl Group {
    pub fn spawn(mut cmd: Command, what: &str) -> Group {
        cmd.process_group(0);
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
        Group {
            child,
            what: what.to_string(),
        }
    }

    fn signal_group(&self, sig: &str) {
        let _ = Command::new("kill")
            .args([sig, "--", &format!("-{}", self.child.id())])
            .stderr(Stdio::null())
            .status();
    }

    /// Waits up to `timeout`; on expiry interrupts the group, then kills it, and panics naming `what`.
    pub fn wait(&mut self, timeout: Duration) -> ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.child.try_wait().expect("try_wait") {
                return s;
            }
            if t0.elapsed() > timeout {
                self.signal_group("-INT");
                std::thread::sleep(Duration::from_secs(3));
                self.signal_group("-KILL");
                let _ = self.child.wait();
                panic!("{} did not finish within {timeout:?}", self.what);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Group {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.signal_group("-INT");
            std::thread::sleep(Duration::from_secs(2));
            self.signal_group("-KILL");
            let _ = self.child.wait();
        }
    }
}

/// launch_scripts/team.sh for `params` (relative to the workspace root).
pub fn team(params: &str, mode: &str, duration: f64, domain: u16, logs: &Path) -> Group {
    let root = workspace_root();
    let mut cmd = Command::new("bash");
    cmd.current_dir(&root)
        .arg(root.join("launch_scripts/team.sh"))
        .args(["--params", params, "--mode", mode])
        .args(["--duration", &duration.to_string()])
        .arg("--log-dir")
        .arg(logs)
        .args(["--timeout", "240"])
        .env("COOP_BIN_DIR", bin_dir())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(logs.join("team.sh.log")).expect("log"));
    ros_env(&mut cmd, domain);
    Group::spawn(cmd, &format!("team.sh --params {params} (domain {domain})"))
}

/// Every log of a run, for failure messages.
pub fn logs_text(dir: &Path) -> String {
    let mut out = String::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    entries.sort();
    for p in entries {
        if p.extension().is_some_and(|e| e == "log") {
            let t = std::fs::read_to_string(&p).unwrap_or_default();
            let tail: Vec<&str> = t.lines().rev().take(8).collect();
            out.push_str(&format!("== {}\n", p.display()));
            for l in tail.into_iter().rev() {
                out.push_str(l);
                out.push('\n');
            }
        }
    }
    out
}

pub fn read_json(path: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&t).unwrap_or_else(|e| panic!("{}: bad JSON: {e}", path.display()))
}

/// The object trace: (step, t, position, quaternion wxyz).
pub fn read_trace(path: &Path) -> Vec<(u64, f64, [f64; 3], [f64; 4])> {
    let t = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    t.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            (
                v[0] as u64,
                v[1],
                [v[2], v[3], v[4]],
                [v[5], v[6], v[7], v[8]],
            )
        })
        .collect()
}

/// Runs a team to completion and checks that team.sh (hence every node) exited 0.
pub fn run_team_ok(params: &str, mode: &str, duration: f64, domain: u16, logs: &Path) {
    let mut g = team(params, mode, duration, domain, logs);
    let status = g.wait(Duration::from_secs(300));
    assert!(
        status.success(),
        "team.sh {params} exited with {status}:\n{}",
        logs_text(logs)
    );
}

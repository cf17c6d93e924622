//! Test helpers: the venv, recorder_node as a child process (killed on drop), a publisher
//! container on the test's own ROS domain, the Python bag checker.

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coop_runtime::{Container, ContainerOptions, RosArgs};
pub use coop_test_support::{venv, venv_python, workspace_root};
use serde_json::Value;

/// A fresh, not yet existing bag folder path under the target's tmp dir.
pub fn bag_path(name: &str) -> PathBuf {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("recorder_tests");
    std::fs::create_dir_all(&base).unwrap();
    let p = base.join(format!("{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

/// [`coop_test_support::ros_env`], and message definitions only from coop_msgs and an explicit
/// `msg_paths` (no inherited `AMENT_PREFIX_PATH`).
pub fn ros_env(cmd: &mut Command, domain: u16) {
    coop_test_support::ros_env(cmd, domain);
    cmd.env_remove("AMENT_PREFIX_PATH");
}

/// A child process with its stderr collected in the background; killed when dropped.
pub struct Proc {
    pub child: Child,
    pub stderr: Arc<Mutex<String>>,
    pub stdout: Option<std::thread::JoinHandle<String>>,
}

impl Proc {
    pub fn spawn(mut cmd: Command) -> Proc {
        cmd.stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().expect("spawn child");
        let err = child.stderr.take().unwrap();
        let mut out = child.stdout.take().unwrap();
        let stderr = Arc::new(Mutex::new(String::new()));
        let s2 = Arc::clone(&stderr);
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                let mut s = s2.lock().unwrap();
                s.push_str(&line);
                s.push('\n');
            }
        });
        let stdout = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            s
        });
        Proc {
            child,
            stderr,
            stdout: Some(stdout),
        }
    }

    /// recorder_node with `args`, on `domain`.
    pub fn recorder(domain: u16, args: &[&str]) -> Proc {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_recorder_node"));
        ros_env(&mut cmd, domain);
        cmd.args(args);
        Proc::spawn(cmd)
    }

    /// Waits until stderr contains every needle (bounded).
    pub fn wait_for_log(&mut self, needles: &[&str], timeout: Duration) -> bool {
        let t0 = Instant::now();
        loop {
            let ok = {
                let s = self.stderr.lock().unwrap();
                needles.iter().all(|n| s.contains(n))
            };
            if ok {
                return true;
            }
            if t0.elapsed() > timeout {
                return false;
            }
            if let Ok(Some(_)) = self.child.try_wait() {
                std::thread::sleep(Duration::from_millis(100));
                let s = self.stderr.lock().unwrap();
                return needles.iter().all(|n| s.contains(n));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    pub fn signal(&self, sig: &str) {
        let st = Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(st.success());
    }

    /// Waits for exit (bounded); kills on timeout and returns None.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Ok(Some(st)) = self.child.try_wait() {
                return Some(st);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        None
    }

    pub fn stderr_text(&self) -> String {
        std::thread::sleep(Duration::from_millis(100));
        self.stderr.lock().unwrap().clone()
    }

    /// All of stdout (after exit).
    pub fn stdout_text(&mut self) -> String {
        self.stdout
            .take()
            .map(|h| h.join().unwrap())
            .unwrap_or_default()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// A publisher container (one participant) on `domain`, loopback only.
pub fn container(domain: u16) -> Container {
    Container::new(
        RosArgs::default(),
        ContainerOptions {
            domain_id: Some(domain),
            localhost_only: Some(true),
            signal_handlers: false,
        },
    )
    .expect("container")
}

/// Runs tests/python/recorder_check.py MODE PATH with `expected`; returns its JSON answer.
pub fn check_bag(mode: &str, path: &Path, expected: &Value) -> Value {
    let exp = path.with_extension("expected.json");
    std::fs::write(&exp, serde_json::to_vec(expected).unwrap()).unwrap();
    let script = workspace_root().join("tests/python/recorder_check.py");
    let mut cmd = Command::new(venv_python());
    cmd.arg(&script).arg(mode).arg(path).arg(&exp);
    let mut p = Proc::spawn(cmd);
    let st = p.wait_exit(Duration::from_secs(120));
    let out = p.stdout_text();
    let err = p.stderr_text();
    assert!(
        st.is_some_and(|s| s.success()),
        "recorder_check.py {mode} {} failed ({st:?}): {err}",
        path.display()
    );
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("bad JSON from checker: {e}: {out}"))
}

/// Asserts the checker found no problem.
pub fn assert_ok(res: &Value, recorder_log: &str) {
    assert_eq!(
        res["ok"],
        Value::Bool(true),
        "bag check problems: {}\nrecorder log:\n{recorder_log}",
        res["problems"]
    );
}

/// `{"type": .., "messages": [..], "match": .., ...}` for one topic.
pub fn topic_spec<T: coop_msgs::RosMessage>(
    msgs: &[T],
    how: &str,
    reliability: &str,
    durability: &str,
) -> Value {
    serde_json::json!({
        "type": T::TYPE_NAME,
        "messages": msgs.iter().map(|m| serde_json::to_value(m).unwrap()).collect::<Vec<_>>(),
        "match": how,
        "reliability": reliability,
        "durability": durability,
    })
}

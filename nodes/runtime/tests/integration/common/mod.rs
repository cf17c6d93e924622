//! Test helpers: the venv with rclpy, the demo node as a child process (killed on drop),
//! the rclpy peer script with a deadline, unique ROS domains.

#![allow(dead_code)]

pub use coop_test_support::{ros_env, venv_python, workspace_root};
use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A ROS domain of its own for each test (and each concurrent test process).
pub fn domain(test_index: u16) -> u16 {
    100 + ((std::process::id() as u16 % 12) * 10 + test_index) % 130
}

/// The demo node, killed when dropped; its stderr collected in the background.
pub struct Demo {
    pub child: Child,
    pub stderr: Arc<Mutex<String>>,
}

impl Demo {
    pub fn spawn(domain: u16, args: &[&str]) -> Demo {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_coop_demo_node"));
        ros_env(&mut cmd, domain);
        cmd.args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().expect("spawn coop_demo_node");
        let err = child.stderr.take().unwrap();
        let stderr = Arc::new(Mutex::new(String::new()));
        let s2 = Arc::clone(&stderr);
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                let mut s = s2.lock().unwrap();
                s.push_str(&line);
                s.push('\n');
            }
        });
        Demo { child, stderr }
    }

    /// Waits until stderr contains `needle` (bounded).
    pub fn wait_for_log(&mut self, needle: &str, timeout: Duration) -> bool {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if self.stderr.lock().unwrap().contains(needle) {
                return true;
            }
            if let Ok(Some(_)) = self.child.try_wait() {
                return self.stderr.lock().unwrap().contains(needle);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }

    /// Waits for exit (bounded); kills on timeout and returns None.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<ExitStatus> {
        wait_child(&mut self.child, timeout)
    }

    pub fn signal(&self, sig: &str) {
        let st = Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(st.success());
    }

    pub fn stderr_text(&self) -> String {
        // Give the reader thread a moment to drain the pipe after exit.
        std::thread::sleep(Duration::from_millis(100));
        self.stderr.lock().unwrap().clone()
    }
}

impl Drop for Demo {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

pub fn wait_child(child: &mut Child, timeout: Duration) -> Option<ExitStatus> {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if let Ok(Some(st)) = child.try_wait() {
            return Some(st);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// Runs tests/python/runtime_peer.py with a deadline; returns its JSON answer.
pub fn peer(domain: u16, args: &[&str], timeout: Duration) -> serde_json::Value {
    let script = workspace_root().join("tests/python/runtime_peer.py");
    let mut cmd = Command::new(venv_python());
    ros_env(&mut cmd, domain);
    cmd.arg(&script)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("spawn python peer");
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let to = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let te = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let st = wait_child(&mut child, timeout);
    let stdout = to.join().unwrap();
    let stderr = te.join().unwrap();
    assert!(
        st.is_some(),
        "python peer {args:?} timed out after {timeout:?}\nstdout: {stdout}\nstderr: {stderr}"
    );
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| {
            panic!("no JSON from peer {args:?}\nstdout: {stdout}\nstderr: {stderr}")
        });
    serde_json::from_str(line).unwrap_or_else(|e| panic!("bad JSON {e}: {line}"))
}

/// A container on `domain`, DDS on loopback only, no signal handlers (the tests' fixed domains).
pub fn loopback_container(domain: u16) -> coop_runtime::Container {
    coop_runtime::Container::new(
        coop_runtime::RosArgs::default(),
        coop_runtime::ContainerOptions {
            domain_id: Some(domain),
            localhost_only: Some(true),
            signal_handlers: false,
        },
    )
    .expect("container")
}

/// A Header whose stamp's seconds number the sample.
pub fn stamp(sec: i32) -> coop_msgs::std_msgs::Header {
    let mut h = coop_msgs::std_msgs::Header::default();
    h.stamp.sec = sec;
    h
}

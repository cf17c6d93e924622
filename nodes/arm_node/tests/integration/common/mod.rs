//! Test helpers: a node binary as a child process (killed on drop, stderr collected), the venv's
//! python, a harness container on a domain of the test's own.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coop_runtime::{Container, ContainerOptions, RosArgs};
pub use coop_test_support::{ros_env, venv_python, workspace_root};

/// A child process, killed when dropped.
pub struct Proc {
    pub child: Child,
    pub stderr: Arc<Mutex<String>>,
}

impl Proc {
    pub fn spawn(bin: &str, domain: u16, args: &[&str]) -> Proc {
        let mut cmd = Command::new(bin);
        ros_env(&mut cmd, domain);
        cmd.current_dir(workspace_root())
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().unwrap_or_else(|e| panic!("spawn {bin}: {e}"));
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
        Proc { child, stderr }
    }
    pub fn text(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }
    /// Waits (bounded) until stderr contains `needle`.
    pub fn wait_for_log(&mut self, needle: &str, timeout: Duration) -> bool {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if self.text().contains(needle) {
                return true;
            }
            if let Ok(Some(_)) = self.child.try_wait() {
                std::thread::sleep(Duration::from_millis(100));
                return self.text().contains(needle);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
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

/// A harness container on `domain`, loopback only, no signal handlers.
pub fn harness(domain: u16) -> Container {
    Container::new(
        RosArgs::parse::<&str>(&[]).unwrap(),
        ContainerOptions {
            domain_id: Some(domain),
            localhost_only: Some(true),
            signal_handlers: false,
        },
    )
    .expect("harness container")
}

/// Runs a python script of tests/python with a deadline; returns its last JSON line.
pub fn python(domain: u16, script: &str, args: &[&str], timeout: Duration) -> serde_json::Value {
    let mut cmd = Command::new(venv_python());
    ros_env(&mut cmd, domain);
    cmd.arg(workspace_root().join("tests/python").join(script))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("spawn python");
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
    let t0 = Instant::now();
    let mut done = false;
    while t0.elapsed() < timeout {
        if let Ok(Some(_)) = child.try_wait() {
            done = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    if !done {
        let _ = child.kill();
    }
    let _ = child.wait();
    let stdout = to.join().unwrap();
    let stderr = te.join().unwrap();
    assert!(
        done,
        "python {script} {args:?} timed out after {timeout:?}\nstdout: {stdout}\nstderr: {stderr}"
    );
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("no JSON from {script}\nstdout: {stdout}\nstderr: {stderr}"));
    serde_json::from_str(line).unwrap_or_else(|e| panic!("bad JSON {e}: {line}"))
}

//! An independent reference in Python (Pinocchio, rclpy, the MCAP readers), asked once per call, and
//! an rclpy peer of a node under test.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::{ros_env, venv_python, workspace_root, Proc};

/// Runs the venv's python on `script` (a path below the workspace root, e.g.
/// `tests/python/model_pinocchio_ref.py`) with `request` as JSON on its stdin and returns the JSON it
/// prints. Fails the test, naming the script and its stderr, when it exits non-zero or prints no JSON.
pub fn python_json(script: &str, request: &serde_json::Value) -> serde_json::Value {
    let path = workspace_root().join(script);
    let mut child = Command::new(venv_python())
        .arg(&path)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", path.display()));
    child
        .stdin
        .take()
        .expect("piped stdin")
        .write_all(request.to_string().as_bytes())
        .unwrap_or_else(|e| panic!("cannot write the request to {}: {e}", path.display()));
    let out = child.wait_with_output().expect("python ran");
    assert!(
        out.status.success(),
        "{} failed ({}): {}",
        path.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{} printed no JSON ({e}): {}",
            path.display(),
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Runs `tests/python/<script>` with `args` on ROS domain `domain` ([`ros_env`]) and a deadline
/// (stopped after `timeout`) and returns the last line of its stdout that is a JSON object: an rclpy
/// peer of a node under test. Fails, with its stdout and stderr, on timeout or without JSON.
pub fn python_peer(
    domain: u16,
    script: &str,
    args: &[&str],
    timeout: Duration,
) -> serde_json::Value {
    let mut cmd = Command::new(venv_python());
    ros_env(&mut cmd, domain);
    cmd.arg(workspace_root().join("tests/python").join(script))
        .args(args);
    let mut p = Proc::builder(cmd).what(script).collect_stdout().spawn();
    let st = p.wait_exit(timeout);
    let stdout = p.stdout_text();
    let stderr = p.log();
    assert!(
        st.is_some(),
        "{script} {args:?} timed out after {timeout:?}\nstdout: {stdout}\nstderr: {stderr}"
    );
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| {
            panic!("no JSON from {script} {args:?}\nstdout: {stdout}\nstderr: {stderr}")
        });
    serde_json::from_str(line).unwrap_or_else(|e| panic!("bad JSON from {script} ({e}): {line}"))
}

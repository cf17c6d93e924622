//! An independent reference in Python (Pinocchio, rclpy, the MCAP readers), asked once per call.

use std::io::Write;
use std::process::{Command, Stdio};

use crate::{venv_python, workspace_root};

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

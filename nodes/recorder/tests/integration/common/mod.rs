//! Test helpers: the venv, recorder_node as a child process (killed on drop), a publisher
//! container on the test's own ROS domain (coop_test_support's loopback container), the Python bag
//! checker.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

pub use coop_test_support::runtime::loopback_container;
pub use coop_test_support::{venv, venv_python, workspace_root, Proc};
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

/// A child with its stdout kept whole and its stderr collected as its log (killed with its process
/// group when dropped).
pub fn spawn(cmd: Command) -> Proc {
    Proc::builder(cmd).collect_stdout().spawn()
}

/// recorder_node with `args`, on `domain`.
pub fn recorder(domain: u16, args: &[&str]) -> Proc {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_recorder_node"));
    ros_env(&mut cmd, domain);
    cmd.args(args);
    Proc::builder(cmd)
        .what(format!("recorder_node (domain {domain})"))
        .collect_stdout()
        .spawn()
}

/// Runs tests/python/recorder_check.py MODE PATH with `expected`; returns its JSON answer.
pub fn check_bag(mode: &str, path: &Path, expected: &Value) -> Value {
    let exp = path.with_extension("expected.json");
    std::fs::write(&exp, serde_json::to_vec(expected).unwrap()).unwrap();
    let script = workspace_root().join("tests/python/recorder_check.py");
    let mut cmd = Command::new(venv_python());
    cmd.arg(&script).arg(mode).arg(path).arg(&exp);
    let mut p = spawn(cmd);
    let st = p.wait_exit(Duration::from_secs(120));
    let out = p.stdout_text();
    let err = p.log();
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

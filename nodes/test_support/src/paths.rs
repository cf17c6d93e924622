//! Where the tests find the repository and the Python venv of independent references.

use std::path::PathBuf;

/// The workspace root (two levels above this crate's manifest), canonical.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

/// The venv with the independent references (rclpy with Fast DDS, Pinocchio, the MCAP readers):
/// `$COOP_VENV`, else `<workspace>/.venv` (made by `.ci/setup_venv.sh`).
pub fn venv() -> PathBuf {
    std::env::var_os("COOP_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join(".venv"))
}

/// The venv's python; fails (never skips) when it is missing.
///
/// ```
/// let py = std::panic::catch_unwind(coop_test_support::venv_python);
/// if let Ok(py) = py {
///     assert!(py.ends_with("bin/python"));
/// }
/// ```
pub fn venv_python() -> PathBuf {
    let py = venv().join("bin/python");
    assert!(
        py.exists(),
        "the Python venv of the test references (rclpy, Pinocchio, mcap, rosbags) is missing at {} \
         (set COOP_VENV or run .ci/setup_venv.sh)",
        py.display()
    );
    py
}

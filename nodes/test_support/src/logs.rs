//! Where a test's run writes its logs, and what a failure message shows of them.

use std::path::{Path, PathBuf};

/// A fresh directory for one run's logs: `$TMPDIR/{prefix}_{tag}_{pid}` (emptied if it exists).
///
/// ```
/// let d = coop_test_support::run_dir("doc", "logs");
/// assert!(d.is_dir() && std::fs::read_dir(&d).unwrap().next().is_none());
/// ```
pub fn run_dir(prefix: &str, tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("{prefix}_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("log dir");
    d
}

/// Every log of a run, for failure messages, in name order: the last 8 lines of each `*.log`, and
/// whole each `*.threads` (what a launcher wrote of every thread of a node that did not end in time).
///
/// ```
/// let d = coop_test_support::run_dir("doc", "logs_text");
/// std::fs::write(d.join("a.log"), "1\n2\n3\n4\n5\n6\n7\n8\n9\n").unwrap();
/// let t = coop_test_support::logs_text(&d);
/// assert!(t.contains("a.log") && t.contains("9") && !t.contains("\n1\n"));
/// ```
pub fn logs_text(dir: &Path) -> String {
    let mut out = String::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    entries.sort();
    for p in entries {
        let keep = match p.extension().and_then(|e| e.to_str()) {
            Some("log") => 8,
            Some("threads") => usize::MAX,
            _ => continue,
        };
        let t = std::fs::read_to_string(&p).unwrap_or_default();
        let tail: Vec<&str> = t.lines().rev().take(keep).collect();
        out.push_str(&format!("== {}\n", p.display()));
        for l in tail.into_iter().rev() {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

//! Reading the analysed runs: every run JSON of a folder (or a JSON file given directly) in the
//! schemas the report reads.

use std::path::{Path, PathBuf};

use crate::errors::AnalysisError;
use crate::schema::*;

/// Reads every run JSON (schema run/v5, or the older run/v2 to v4) in a folder, or a JSON file given
/// directly.
pub fn read_runs(path: &Path) -> Result<Vec<(PathBuf, RunReport)>, AnalysisError> {
    let mut files = Vec::new();
    if path.is_file() {
        files.push(path.to_path_buf());
    } else {
        let rd = std::fs::read_dir(path).map_err(|e| AnalysisError::io(path, "read folder", e))?;
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().and_then(|s| s.to_str()) == Some("json")
                && p.file_name().and_then(|s| s.to_str()) != Some("report.json")
            {
                files.push(p);
            }
        }
        files.sort();
    }
    let mut out = Vec::new();
    for p in files {
        let text = std::fs::read_to_string(&p).map_err(|e| AnalysisError::io(&p, "read", e))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| AnalysisError::Json {
                path: p.clone(),
                source: e,
            })?;
        let schema = v.get("schema").and_then(|s| s.as_str());
        if !schema.is_some_and(|s| RUN_SCHEMAS_READ.contains(&s)) {
            continue;
        }
        let r: RunReport = serde_json::from_value(v).map_err(|e| AnalysisError::Json {
            path: p.clone(),
            source: e,
        })?;
        out.push((p, r));
    }
    if out.is_empty() {
        return Err(AnalysisError::NotABag {
            path: path.into(),
            reason: format!(
                "no run JSON with schema {} (run coop-analyze --bag first)",
                RUN_SCHEMAS_READ.join(" or ")
            ),
        });
    }
    Ok(out)
}

//! The profiles figure `profiles_internal_force.png/.svg`: |f_int| of arms 1 and 4 over time,
//! the unbiased run of the ideal profile against that of the hardware profile.

use std::path::{Path, PathBuf};

use super::comparisons::arms_1_and_4;
use super::profiles::unbiased_of;
use crate::errors::AnalysisError;
use crate::schema::*;

/// File stem of the profiles figure (PNG + SVG beside report.md).
pub const PROFILES_FIGURE: &str = "profiles_internal_force";

/// Whether the profiles figure was drawn: its files, or why not.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfilesFigure {
    Written(Vec<String>),
    Skipped(String),
}

/// Draws `profiles_internal_force.png/.svg` into `out`: |f_int| of arms 1 and 4 over time, the
/// first unbiased run of the ideal profile against the first of the hardware profile, from their
/// `<run>_internal_force.csv` beside the run JSON. Skipped (with the reason) when a profile has no
/// unbiased run or a run has no series file.
pub fn draw_profiles_figure(
    runs: &[(PathBuf, RunReport)],
    out: &Path,
) -> Result<ProfilesFigure, AnalysisError> {
    let mut picked = Vec::new();
    for p in PROFILES {
        match unbiased_of(runs, p).next() {
            Some(x) => picked.push(x),
            None => {
                return Ok(ProfilesFigure::Skipped(format!(
                    "the report has no unbiased run of the {p} profile"
                )))
            }
        }
    }
    let mut loaded = Vec::new();
    for (json, r) in &picked {
        let csv = json
            .parent()
            .unwrap_or(Path::new("."))
            .join(crate::force_series::file_name(&r.run_name));
        if !csv.is_file() {
            return Ok(ProfilesFigure::Skipped(format!(
                "run `{}` has no {} (analysed by an older coop-analyze)",
                r.run_name,
                csv.display()
            )));
        }
        loaded.push((r, crate::force_series::ForceSeries::read(&csv)?));
    }
    let mut arms = Vec::new();
    for pick in [0usize, 1] {
        let mut lines = Vec::new();
        let mut arm_id = None;
        for (r, series) in &loaded {
            let (a1, a4) = arms_1_and_4(r);
            let Some(a) = (if pick == 0 { a1 } else { a4 }) else {
                continue;
            };
            arm_id.get_or_insert(a.arm_id);
            if let Some(points) = series.arm(&a.name) {
                lines.push(crate::plots::ProfileLine {
                    profile: r.profile.clone(),
                    run_name: r.run_name.clone(),
                    arm_name: a.name.clone(),
                    points,
                });
            }
        }
        if let Some(id) = arm_id {
            if !arms.iter().any(|(i, _)| *i == id) {
                arms.push((id, lines));
            }
        }
    }
    if arms.iter().all(|(_, l)| l.is_empty()) {
        return Ok(ProfilesFigure::Skipped(
            "the series files hold neither arm 1 nor arm 4".into(),
        ));
    }
    let files = crate::plots::profiles_internal_force(&out.join(PROFILES_FIGURE), &arms)?;
    Ok(ProfilesFigure::Written(files))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::read_runs;
    use crate::report::tests::four_runs;

    #[test]
    fn report_draws_the_profiles_figure_from_the_runs_series_files() {
        let dir =
            std::env::temp_dir().join(format!("coop_analysis_prof_fig_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut dirs = Vec::new();
        for (_, r) in four_runs() {
            let d = dir.join(&r.run_name);
            std::fs::create_dir_all(&d).unwrap();
            let mut j = serde_json::to_value(&r).unwrap();
            if r.run_name == "unbiased" {
                // JSON of the older schema, without the profile: still reads, as ideal
                j["schema"] = "coop_analysis/run/v2".into();
                j.as_object_mut().unwrap().remove("profile");
                j["source"].as_object_mut().unwrap().remove("world_file");
            }
            std::fs::write(d.join(format!("{}.json", r.run_name)), j.to_string()).unwrap();
            let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.1).collect();
            let amp = if r.profile == "hardware" { 2.0 } else { 1.0 };
            crate::force_series::ForceSeries {
                arms: (1..=4)
                    .map(|i| {
                        let v = t
                            .iter()
                            .map(|x| amp * (1.0 + (x * i as f64).sin()))
                            .collect();
                        (format!("arm{i}"), v)
                    })
                    .collect(),
                t,
            }
            .write(&d.join(crate::force_series::file_name(&r.run_name)))
            .unwrap();
            dirs.push(d);
        }
        let out = dir.join("report");
        let (md, _json, rep) = crate::report_to_dir(&dirs, &out).unwrap();
        assert_eq!(rep.runs[0].profile, "ideal");
        assert_eq!(rep.profiles[0].run_name.as_deref(), Some("unbiased"));
        assert_eq!(rep.profiles[0].world_file, None);
        assert_eq!(
            rep.figures,
            ["profiles_internal_force.png", "profiles_internal_force.svg"]
        );
        for f in &rep.figures {
            assert!(std::fs::metadata(out.join(f)).unwrap().len() > 5_000, "{f}");
        }
        let svg = std::fs::read_to_string(out.join("profiles_internal_force.svg")).unwrap();
        assert!(
            svg.contains("hardware profile (run unbiased_hardware, arm4)"),
            "legend"
        );
        let text = std::fs::read_to_string(md).unwrap();
        assert!(text.contains("![profiles_internal_force.png](profiles_internal_force.png)"));
        // a run without its series file: skipped, saying which
        std::fs::remove_file(dirs[2].join("unbiased_hardware_internal_force.csv")).unwrap();
        let all: Vec<_> = dirs.iter().flat_map(|d| read_runs(d).unwrap()).collect();
        match draw_profiles_figure(&all, &out).unwrap() {
            ProfilesFigure::Skipped(why) => assert!(
                why.contains("unbiased_hardware_internal_force.csv"),
                "{why}"
            ),
            other => panic!("{other:?}"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

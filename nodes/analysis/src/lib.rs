//! # coop_analysis
//!
//! Offline analysis of a recorded run of the cooperative-manipulation suite (a rosbag2/MCAP bag
//! with the topics of the node protocol), as in section IV of the paper:
//!
//! | module | what | paper |
//! | --- | --- | --- |
//! | [`recording`] | bag folder / bare `.mcap` reader, topic decoding | - |
//! | [`params`] | grasp estimates and truths, sensor offsets, from ROS 2 parameter files | IV-A |
//! | [`stats`] | mean, std, peaks, moving average | IV-B |
//! | [`analysis`] | the whole run: forces, tracking, end-effector drift, platforms | (9), (24), IV-B |
//! | [`schema`] | the JSON written (`coop_analysis/run/v5`, `coop_analysis/report/v1`) | - |
//! | [`plots`] | Fig. 6, Fig. 7/8 and more as PNG + SVG | Fig. 6-8 |
//! | [`report`] | markdown per run, the comparison with the paper, the profiles (ideal, hardware) | IV-B |
//! | [`force_series`] | `<run>_internal_force.csv`: |f_int| per arm over time, for the report's figure | Fig. 7/8 |
//! | [`sweeps`] | the hardware profile over seeds and its sensitivity to each imperfection | IV-B |
//! | [`compare`] | a faulty run beside its nominal run: the internal-force cost of the fault | (24) |
//!
//! The command line is `coop-analyze` (see `src/main.rs`, or `coop-analyze --help`).

pub mod analysis;
pub mod compare;
pub mod completeness;
pub mod errors;
pub mod force_series;
pub mod params;
pub mod plots;
pub mod recording;
pub mod report;
pub mod schema;
pub mod stats;
pub mod sweeps;

pub use analysis::{analyze, AnalysisConfig, RunSeries};
pub use completeness::Completeness;
pub use errors::AnalysisError;
pub use params::TeamParams;
pub use recording::Recording;
pub use schema::{Report, RunReport};

use std::path::{Path, PathBuf};

/// Files written for one run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub json: PathBuf,
    pub markdown: PathBuf,
    pub figures: Vec<PathBuf>,
    pub report: RunReport,
}

/// Analyses a bag and writes `<name>.json`, `<name>.md`, `<name>_internal_force.csv` and (if
/// `plots`) the figures into `out`.
pub fn analyze_to_dir(
    bag: &Path,
    params: &TeamParams,
    cfg: &AnalysisConfig,
    out: &Path,
    plots: bool,
) -> Result<RunOutput, AnalysisError> {
    let rec = Recording::read(bag)?;
    let (mut report, series) = analyze(&rec, params, cfg)?;
    if let Some(f) = &cfg.record_summary {
        let (c, warnings) = Completeness::check(f, &rec.topics)?;
        report.completeness = Some(c);
        report.warnings.extend(warnings);
    }
    std::fs::create_dir_all(out).map_err(|e| AnalysisError::io(out, "create folder", e))?;
    if plots {
        report.figures = plots::run_figures(&series, out)?;
    }
    force_series::ForceSeries::from_run(&series)
        .write(&out.join(force_series::file_name(&cfg.run_name)))?;
    let json = out.join(format!("{}.json", cfg.run_name));
    let text = serde_json::to_string_pretty(&report).map_err(|e| AnalysisError::Json {
        path: json.clone(),
        source: e,
    })?;
    std::fs::write(&json, text + "\n").map_err(|e| AnalysisError::io(&json, "write", e))?;
    let markdown = out.join(format!("{}.md", cfg.run_name));
    std::fs::write(&markdown, report::run_markdown(&report))
        .map_err(|e| AnalysisError::io(&markdown, "write", e))?;
    Ok(RunOutput {
        json,
        markdown,
        figures: report.figures.iter().map(|f| out.join(f)).collect(),
        report,
    })
}

/// Combines run folders (or run JSON files) into `report.md` and `report.json` in `out`, with the
/// profiles figure (`profiles_internal_force.png/.svg`) when the unbiased runs of both profiles
/// are there.
pub fn report_to_dir(
    runs: &[PathBuf],
    out: &Path,
) -> Result<(PathBuf, PathBuf, Report), AnalysisError> {
    let mut all = Vec::new();
    for r in runs {
        all.extend(report::read_runs(r)?);
    }
    std::fs::create_dir_all(out).map_err(|e| AnalysisError::io(out, "create folder", e))?;
    let figure = report::draw_profiles_figure(&all, out)?;
    let (rep, md) = report::combine(&all, &figure);
    let json = out.join("report.json");
    let text = serde_json::to_string_pretty(&rep).map_err(|e| AnalysisError::Json {
        path: json.clone(),
        source: e,
    })?;
    std::fs::write(&json, text + "\n").map_err(|e| AnalysisError::io(&json, "write", e))?;
    let mdp = out.join("report.md");
    std::fs::write(&mdp, md).map_err(|e| AnalysisError::io(&mdp, "write", e))?;
    Ok((mdp, json, rep))
}

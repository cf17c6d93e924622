//! The analysis of one run: internal wrenches (24) per arm in the object frame, smoothed with the
//! 300 ms moving average, their statistics and peaks; object tracking error; end-effector paths
//! against the ideal path of (9); platform paths. Produces the [`RunReport`] (JSON) and the
//! [`RunSeries`] the plots draw.
//!
//! | module | step |
//! | --- | --- |
//! | `timeline` | T_s, t_s, the statistics window, the loops of the figure eight |
//! | `sensor_frames` | sensor -> object frame maps of every arm |
//! | `internal_force` | internal (24) and external (26) wrenches, their figures over the window |
//! | `tracking` | object tracking error, the desired path's extent and reversals |
//! | `end_effector` | actual, ideal, commanded (9) and reference end-effector paths |
//! | `arm` | one arm's report entry (grasp, internal-force figures) and plot series |
//! | `platforms` | platform paths and their arms' end-effector centre |
//! | `statistics` | vector statistics in the report's form |
//! | `series` | the time series the plots draw |

mod arm;
mod end_effector;
mod internal_force;
mod platforms;
mod sensor_frames;
mod series;
mod statistics;
mod timeline;
mod tracking;

pub use series::{ArmSeries, PlatformSample, RunSeries};
pub use statistics::reversals;
pub use timeline::Loop;

use coop_graph::topics;

use crate::errors::AnalysisError;
use crate::params::TeamParams;
use crate::recording::Recording;
use crate::schema::*;
use timeline::{statistics_window, Timeline};

/// Settings of one analysis.
#[derive(Debug, Clone)]
pub struct AnalysisConfig {
    pub run_name: String,
    /// Moving-average window (s), the paper's T_ma = 300 ms.
    pub moving_average_s: f64,
    /// Peak threshold (N); `None`: per arm mean + 2 std of the smoothed norm.
    pub peak_threshold: Option<f64>,
    pub peak_min_separation_s: f64,
    pub loop_deadband_m: f64,
    /// Statistics window (s from t_s); `None`: [0, end of the desired motion].
    pub window: Option<(f64, f64)>,
    /// Grasp geometry used in (24)-(25) and for the sensor -> object rotation: the controllers'
    /// estimates (the paper's choice) or, where known, the true grasps.
    pub use_true_grasp: bool,
    /// The deployment shape the run used (reported as given).
    pub deployment: Option<String>,
    /// The recorder's per-topic counts (its `summary_file`): the bag is checked against them.
    pub record_summary: Option<std::path::PathBuf>,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            run_name: "run".into(),
            moving_average_s: 0.3,
            peak_threshold: None,
            peak_min_separation_s: 2.0,
            loop_deadband_m: 0.02,
            window: None,
            use_true_grasp: false,
            deployment: None,
            record_summary: None,
        }
    }
}

/// Every arm of the parameters must have wrenches in the bag; arms with wrenches that the
/// parameters do not name are left out of (24) with a warning.
fn check_arms(
    rec: &Recording,
    params: &TeamParams,
    warnings: &mut Vec<String>,
) -> Result<(), AnalysisError> {
    if params.arms.is_empty() {
        return Err(AnalysisError::Data(
            "the parameters name no arm (grasp.rho / grasp.eta)".into(),
        ));
    }
    for a in &params.arms {
        if rec.arms.get(&a.name).is_none_or(|r| r.wrench.is_empty()) {
            return Err(AnalysisError::Data(format!(
                "{}: no {} messages (arms with wrenches in the bag: {:?})",
                rec.source.display(),
                topics::wrench(&a.name),
                rec.arms
                    .values()
                    .filter(|r| !r.wrench.is_empty())
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
            )));
        }
    }
    for name in rec.arms.keys() {
        if !params.arms.iter().any(|a| &a.name == name) && !rec.arms[name].wrench.is_empty() {
            warnings.push(format!(
                "arm {name} is in the bag but not in the parameters: left out of (24)"
            ));
        }
    }
    Ok(())
}

/// The bag and parameter files a report was made from.
fn source(rec: &Recording, params: &TeamParams) -> Source {
    Source {
        bag: rec.source.display().to_string(),
        files: rec.files.iter().map(|f| f.display().to_string()).collect(),
        topics: rec.topics.iter().map(TopicCount::from).collect(),
        params_files: params
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect(),
        world_file: params.world_file.as_ref().map(|f| f.display().to_string()),
        world_seed: params.world_seed,
        world_ideal: params.world_ideal.clone(),
    }
}

/// An estimate more than this off its true grasp orientation (deg) makes a run biased: half the
/// paper's 5 deg bias, and 5 sigma of the hardware profile's seating (0.5 deg per axis,
/// params/world_paper_hardware.yaml), so that a seated grasp alone never does.
pub const BIAS_THRESHOLD_DEG: f64 = 2.5;

/// Biased when some arm's estimated grasp orientation is more than [`BIAS_THRESHOLD_DEG`] off the
/// truth.
fn variant(arms: &[ArmReport]) -> Variant {
    let mut max_err = (0.0f64, None::<String>);
    for a in arms {
        if a.grasp.orientation_error_deg > max_err.0 {
            max_err = (a.grasp.orientation_error_deg, Some(a.name.clone()));
        }
    }
    Variant {
        biased: max_err.0 > BIAS_THRESHOLD_DEG,
        max_grasp_orientation_error_deg: max_err.0,
        biased_arm: if max_err.0 > BIAS_THRESHOLD_DEG {
            max_err.1
        } else {
            None
        },
    }
}

/// Analyses one recording.
pub fn analyze(
    rec: &Recording,
    params: &TeamParams,
    cfg: &AnalysisConfig,
) -> Result<(RunReport, RunSeries), AnalysisError> {
    let mut warnings = rec.warnings.clone();
    check_arms(rec, params, &mut warnings)?;
    let tl = Timeline::new(rec, params, cfg)?;
    let maps = sensor_frames::sensor_maps(rec, params, cfg, &mut warnings);
    let iw = internal_force::internal_wrenches(&tl, params, cfg, &maps)?;
    // the same wrenches rotated with the true grasps too, where they are known and not already used: what
    // the offset of an arm is judged with besides the estimates (a wrong estimate rotates a force into it)
    let iw_true = if !cfg.use_true_grasp && params.arms.iter().all(|a| a.true_eta.is_some()) {
        let t = AnalysisConfig {
            use_true_grasp: true,
            ..cfg.clone()
        };
        let maps_true = sensor_frames::sensor_maps(rec, params, &t, &mut Vec::new());
        Some(internal_force::internal_wrenches(
            &tl, params, &t, &maps_true,
        )?)
    } else {
        None
    };
    let window = statistics_window(&tl, cfg, &iw.stamps, &iw.t)?;
    let rec_diff = internal_force::recorded_internal_diff(rec, params, &iw);
    let (trk, tracking) = tracking::object_tracking(&tl, window.bounds, &mut warnings);
    let trajectory = tracking::trajectory_report(&tl, window.bounds, window.motion_end);

    let steps = arm::RunSteps {
        tl: &tl,
        cfg,
        maps: &maps,
        iw: &iw,
        iw_true: iw_true.as_ref(),
        window: &window,
        recorded_diff: &rec_diff,
    };
    let (arms, series_arms): (Vec<_>, Vec<_>) = params
        .arms
        .iter()
        .enumerate()
        .map(|(i, a)| arm::arm(&steps, i, a, &mut warnings))
        .unzip();
    let (platforms, pl_series) = platforms::platforms(&tl, window.bounds, &arms);

    let report = RunReport {
        schema: RUN_SCHEMA.into(),
        run_name: cfg.run_name.clone(),
        source: source(rec, params),
        settings: Settings {
            ts: tl.ts,
            moving_average_s: cfg.moving_average_s,
            moving_average_samples: iw.smoothing_samples,
            peak_threshold: cfg.peak_threshold,
            peak_min_separation_s: cfg.peak_min_separation_s,
            loop_deadband_m: cfg.loop_deadband_m,
            wrench_transform: sensor_frames::wrench_transform_text(
                params,
                &maps.offsets,
                cfg.use_true_grasp,
            ),
        },
        timing: Timing {
            t_start_abs: tl.t0 as f64 * 1e-9,
            t_start_source: tl.t0_source.into(),
            window: [window.bounds.0, window.bounds.1],
            steps: window.steps.len(),
        },
        variant: variant(&arms),
        profile: profile_of_world_file(params.world_file.as_deref()).into(),
        arms,
        internal_force_sum_max: iw.sum_max,
        object_tracking: tracking,
        trajectory,
        platforms,
        figures: Vec::new(),
        warnings,
        deployment: cfg.deployment.clone(),
        completeness: None,
    };
    let since_start = |s: &[(crate::recording::Nanos, nalgebra::Isometry3<f64>)]| {
        s.iter()
            .filter(|(t, _)| *t >= tl.t0)
            .map(|(t, p)| (tl.secs(*t), p.translation.vector))
            .collect()
    };
    let series = RunSeries {
        run_name: cfg.run_name.clone(),
        arms: series_arms,
        object_desired: since_start(&rec.object_desired_pose),
        object_actual: since_start(&rec.object_pose),
        tracking_error: trk.iter().map(|x| (tl.secs(x.0), x.1.norm())).collect(),
        platforms: pl_series,
        window: window.bounds,
    };
    Ok((report, series))
}

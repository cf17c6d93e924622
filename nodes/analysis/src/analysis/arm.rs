//! One arm's entry of the report (grasp, internal-force figures, end-effector deviations) and its
//! time series for the plots.

use nalgebra::Isometry3;

use super::end_effector::{actual_positions, ee_paths, ee_report, EePaths};
use super::internal_force::{in_window, InternalWrenches};
use super::sensor_frames::{offset_source_name, SensorMaps};
use super::series::ArmSeries;
use super::statistics::{ang, arr3, lin, loop_means, vec3_stats, wxyz};
use super::timeline::{Timeline, Window};
use super::AnalysisConfig;
use crate::params::{ArmParams, OffsetSource};
use crate::recording::Nanos;
use crate::schema::{ArmReport, GraspReport};
use crate::stats::peaks;

/// The estimated and the true grasp of an arm, their difference, and its sensor offset.
fn grasp_report(
    a: &ArmParams,
    paths: &EePaths,
    (off, src): (Isometry3<f64>, OffsetSource),
) -> GraspReport {
    let true_grasp = &paths.true_grasp;
    GraspReport {
        rho: arr3(&a.rho),
        eta_wxyz: wxyz(&a.eta),
        true_rho: arr3(&true_grasp.translation.vector),
        true_eta_wxyz: wxyz(&true_grasp.rotation),
        true_source: paths.true_source.into(),
        orientation_error_deg: (true_grasp.rotation.inverse() * a.eta).angle().to_degrees(),
        position_error_m: (true_grasp.translation.vector - a.rho).norm(),
        sensor_in_ee_xyz: arr3(&off.translation.vector),
        sensor_in_ee_rotvec: arr3(&off.rotation.scaled_axis()),
        sensor_offset_source: offset_source_name(src),
    }
}

/// What every arm's entry is made from: the run's earlier steps.
pub(super) struct RunSteps<'a> {
    pub tl: &'a Timeline<'a>,
    pub cfg: &'a AnalysisConfig,
    pub maps: &'a SensorMaps,
    pub iw: &'a InternalWrenches,
    /// The same with the true grasps, where known and `iw` has the estimates.
    pub iw_true: Option<&'a InternalWrenches>,
    pub window: &'a Window,
    /// Per arm: largest difference to the recorded internal force (N).
    pub recorded_diff: &'a [Option<f64>],
}

/// The report entry and plot series of arm `a` (index `i` in the parameters): its grasp, its
/// internal-force figures over the window (statistics, peaks, loops), its end-effector paths.
pub(super) fn arm(
    run: &RunSteps,
    i: usize,
    a: &ArmParams,
    warnings: &mut Vec<String>,
) -> (ArmReport, ArmSeries) {
    let (tl, iw, window, cfg) = (run.tl, run.iw, run.window, run.cfg);
    let paths = ee_paths(tl, a, warnings);
    let ee = ee_report(tl, window.bounds, &paths);
    let tw = &window.t;
    let fw = in_window(&iw.internal[i], window, lin);
    let st = vec3_stats(tw, &fw);
    let thr = cfg
        .peak_threshold
        .unwrap_or(st.mean_norm + 2.0 * st.std_norm);
    let norms: Vec<f64> = fw.iter().map(|v| v.norm()).collect();
    let report = ArmReport {
        name: a.name.clone(),
        arm_id: a.arm_id,
        platform: paths.platform.clone(),
        grasp: grasp_report(a, &paths, run.maps.offsets[i]),
        internal_force: st,
        internal_force_true_grasp: run
            .iw_true
            .map(|w| vec3_stats(tw, &in_window(&w.internal[i], window, lin))),
        internal_force_raw: vec3_stats(tw, &in_window(&iw.internal_raw[i], window, lin)),
        internal_torque: vec3_stats(tw, &in_window(&iw.internal[i], window, ang)),
        external_force: vec3_stats(tw, &in_window(&iw.external[i], window, lin)),
        peaks: peaks(tw, &norms, thr, cfg.peak_min_separation_s),
        peak_threshold: thr,
        loops: loop_means(&fw, &window.loops),
        recorded_internal_max_diff: run.recorded_diff[i],
        ee,
    };
    (report, arm_series(tl, a, i, iw, &paths))
}

/// The plot series of arm `a` (index `i` in the parameters), seconds from t_s.
fn arm_series(
    tl: &Timeline,
    a: &ArmParams,
    i: usize,
    iw: &InternalWrenches,
    paths: &EePaths,
) -> ArmSeries {
    let to_s = |v: &[(Nanos, nalgebra::Vector3<f64>)]| -> Vec<(f64, nalgebra::Vector3<f64>)> {
        v.iter().map(|(t, p)| (tl.secs(*t), *p)).collect()
    };
    ArmSeries {
        name: a.name.clone(),
        arm_id: a.arm_id,
        t: iw.t.clone(),
        internal_raw: iw.internal_raw[i].clone(),
        internal: iw.internal[i].clone(),
        external_raw: iw.external_raw[i].clone(),
        external: iw.external[i].clone(),
        commanded: to_s(&paths.commanded),
        reference: to_s(&paths.reference),
        actual: to_s(&actual_positions(paths)),
        drift: to_s(&paths.drift),
        ideal: paths
            .ideal
            .iter()
            .filter(|(t, _)| *t >= tl.t0)
            .map(|(t, p)| (tl.secs(*t), p.translation.vector))
            .collect(),
    }
}

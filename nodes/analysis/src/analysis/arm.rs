//! One arm's entry of the report (grasp, internal-force figures, end-effector deviations) and its
//! time series for the plots.

use nalgebra::Isometry3;

use super::end_effector::{actual_positions, EePaths};
use super::internal_force::{ArmForceStats, InternalWrenches};
use super::sensor_frames::offset_source_name;
use super::series::ArmSeries;
use super::statistics::{arr3, wxyz};
use super::timeline::Timeline;
use crate::params::{ArmParams, OffsetSource};
use crate::recording::Nanos;
use crate::schema::{ArmReport, EeReport, GraspReport};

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

/// The report of arm `a`.
pub(super) fn arm_report(
    a: &ArmParams,
    paths: &EePaths,
    ee: EeReport,
    forces: ArmForceStats,
    offset: (Isometry3<f64>, OffsetSource),
    recorded_internal_max_diff: Option<f64>,
) -> ArmReport {
    ArmReport {
        name: a.name.clone(),
        arm_id: a.arm_id,
        platform: paths.platform.clone(),
        grasp: grasp_report(a, paths, offset),
        internal_force: forces.internal_force,
        internal_force_raw: forces.internal_force_raw,
        internal_torque: forces.internal_torque,
        external_force: forces.external_force,
        peaks: forces.peaks,
        peak_threshold: forces.peak_threshold,
        loops: forces.loops,
        recorded_internal_max_diff,
        ee,
    }
}

/// The plot series of arm `a` (index `i` in the parameters), seconds from t_s.
pub(super) fn arm_series(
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

//! The internal wrenches (24) and external parts (26) of every arm in the object frame, at the
//! steps with a wrench of every arm (less the offset its arm subtracted, `/{arm}/sensor_offset`),
//! smoothed by the moving average T_ma; the difference to the recorded `/object/internal_wrench`.

use coop_control::team::{internal_wrench, sensor_to_object};
use nalgebra::{Vector3, Vector6};

use super::sensor_frames::SensorMaps;
use super::statistics::lin;
use super::timeline::{Timeline, Window};
use super::AnalysisConfig;
use crate::errors::AnalysisError;
use crate::params::TeamParams;
use crate::recording::{in_force_at, lookup, Nanos, Recording};
use crate::stats::moving_average6;

/// Per arm (parameter order), one wrench a step.
type ArmWrenches = Vec<Vec<Vector6<f64>>>;

/// Per arm (parameter order) and analysed step: the wrenches of (24)-(26), object frame.
pub(super) struct InternalWrenches {
    /// Stamps of the analysed steps and their seconds from t_s.
    pub stamps: Vec<Nanos>,
    pub t: Vec<f64>,
    /// Internal part (24) and external part (26), before and after smoothing.
    pub internal_raw: ArmWrenches,
    pub external_raw: ArmWrenches,
    pub internal: ArmWrenches,
    pub external: ArmWrenches,
    /// Largest |sum of the internal forces| over the steps (zero up to rounding).
    pub sum_max: f64,
    /// Samples of the moving-average window.
    pub smoothing_samples: usize,
}

/// The steps with a wrench of every arm, and each arm's wrench there in the object frame.
fn object_frame_wrenches(
    rec: &Recording,
    params: &TeamParams,
    maps: &SensorMaps,
) -> Result<(Vec<Nanos>, ArmWrenches), AnalysisError> {
    let n = params.arms.len();
    let maps = &maps.maps;
    let first = &rec.arms[&params.arms[0].name].wrench;
    let mut stamps: Vec<Nanos> = Vec::with_capacity(first.len());
    let mut f_o: ArmWrenches = vec![Vec::with_capacity(first.len()); n];
    let mut row = vec![Vector6::zeros(); n];
    'steps: for (t, _) in first {
        for (i, a) in params.arms.iter().enumerate() {
            let arm = &rec.arms[&a.name];
            match lookup(&arm.wrench, *t, 0) {
                // less the offset the arm subtracted (its sensor tare), as the live node does
                Some(w) => {
                    let off = in_force_at(&arm.sensor_offset, *t)
                        .copied()
                        .unwrap_or_else(Vector6::zeros);
                    row[i] = sensor_to_object(&maps[i].0, &maps[i].1, &(w - off))
                }
                None => continue 'steps,
            }
        }
        stamps.push(*t);
        for i in 0..n {
            f_o[i].push(row[i]);
        }
    }
    if stamps.is_empty() {
        return Err(AnalysisError::Data(
            "no step has a wrench of every arm (stamps do not line up)".into(),
        ));
    }
    Ok((stamps, f_o))
}

/// Splits every step's object-frame wrenches into internal (24) and external (26) parts with the
/// grasp points rho_i (25), and smooths both with the moving average of `cfg`.
pub(super) fn internal_wrenches(
    tl: &Timeline,
    params: &TeamParams,
    cfg: &AnalysisConfig,
    maps: &SensorMaps,
) -> Result<InternalWrenches, AnalysisError> {
    let (stamps, f_o) = object_frame_wrenches(tl.rec, params, maps)?;
    let n = params.arms.len();
    let steps = stamps.len();
    let mut int_raw: ArmWrenches = vec![Vec::with_capacity(steps); n];
    let mut ext_raw: ArmWrenches = vec![Vec::with_capacity(steps); n];
    let mut out = vec![Vector6::zeros(); n];
    let mut fk = vec![Vector6::zeros(); n];
    let mut sum_max = 0.0f64;
    for k in 0..steps {
        for (dst, src) in fk.iter_mut().zip(&f_o) {
            *dst = src[k];
        }
        internal_wrench(&maps.rho, &fk, &mut out)
            .map_err(|e| AnalysisError::Data(e.to_string()))?;
        let s: Vector3<f64> = out.iter().map(lin).sum();
        sum_max = sum_max.max(s.norm());
        for i in 0..n {
            int_raw[i].push(out[i]);
            ext_raw[i].push(fk[i] - out[i]);
        }
    }
    let smoothing_samples = ((cfg.moving_average_s / tl.ts).round() as usize).max(1);
    let smooth = |x: &ArmWrenches| -> ArmWrenches {
        x.iter()
            .map(|x| moving_average6(x, smoothing_samples))
            .collect()
    };
    Ok(InternalWrenches {
        t: stamps.iter().map(|t| tl.secs(*t)).collect(),
        internal: smooth(&int_raw),
        external: smooth(&ext_raw),
        stamps,
        internal_raw: int_raw,
        external_raw: ext_raw,
        sum_max,
        smoothing_samples,
    })
}

/// Per arm: the largest difference (N) between our raw internal force and the one recorded on
/// `/object/internal_wrench` at the same step (`None`: not recorded for that arm).
pub(super) fn recorded_internal_diff(
    rec: &Recording,
    params: &TeamParams,
    iw: &InternalWrenches,
) -> Vec<Option<f64>> {
    let mut rec_diff: Vec<Option<f64>> = vec![None; params.arms.len()];
    if !rec.internal_wrench.is_empty() {
        for (k, t) in iw.stamps.iter().enumerate() {
            let Some(m) = lookup(&rec.internal_wrench, *t, 0) else {
                continue;
            };
            for (i, a) in params.arms.iter().enumerate() {
                if let Some(w) = m.arms.iter().find(|w| {
                    w.arm_name == a.name || (w.arm_name.is_empty() && w.arm_id == a.arm_id)
                }) {
                    let f = &w.internal.force;
                    let d = (lin(&iw.internal_raw[i][k]) - Vector3::new(f.x, f.y, f.z)).norm();
                    rec_diff[i] = Some(rec_diff[i].map_or(d, |x: f64| x.max(d)));
                }
            }
        }
    }
    rec_diff
}

/// The force part (`lin`) or torque part (`ang`) of one arm's wrenches at the window's steps.
pub(super) fn in_window(
    w: &[Vector6<f64>],
    window: &Window,
    part: fn(&Vector6<f64>) -> Vector3<f64>,
) -> Vec<Vector3<f64>> {
    window.steps.iter().map(|&k| part(&w[k])).collect()
}

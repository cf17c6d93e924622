//! From the wrist sensor frame to the object frame: per arm the sensor -> end-effector offset
//! T_es (parameters, URDF or /tf) and the grasp orientation R_oe = R(eta_i) the wrenches are
//! rotated with, and the grasp points rho_i used in (25).

use std::collections::BTreeMap;

use coop_graph::frames;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use super::AnalysisConfig;
use crate::params::{OffsetSource, TeamParams};
use crate::recording::{lookup, Recording};

/// The maps of every arm (parameter order) from its sensor frame into the object frame.
pub(super) struct SensorMaps {
    /// T_es of each arm and where it came from.
    pub offsets: Vec<(Isometry3<f64>, OffsetSource)>,
    /// (R(eta_i), T_es): what `sensor_to_object` takes.
    pub maps: Vec<(UnitQuaternion<f64>, Isometry3<f64>)>,
    /// rho_i of the grasps used.
    pub rho: Vec<Vector3<f64>>,
}

/// Sensor frame in the end-effector frame from /tf (frames `{arm}_ft_sensor`, `{arm}_ee` with
/// the same parent), at their first common stamp.
fn tf_sensor_offset(rec: &Recording, arm: &str) -> Option<Isometry3<f64>> {
    let s = rec.tf.get(&frames::arm_ft_sensor(arm))?;
    let e = rec.tf.get(&frames::arm_ee(arm))?;
    if s.parent != e.parent {
        return None;
    }
    for (t, ts) in &s.samples {
        if let Some(te) = lookup(&e.samples, *t, 0) {
            return Some(te.inverse() * ts);
        }
    }
    None
}

/// The sensor maps of the grasps `cfg` asks for (estimates, or the true grasps where known).
pub(super) fn sensor_maps(
    rec: &Recording,
    params: &TeamParams,
    cfg: &AnalysisConfig,
    warnings: &mut Vec<String>,
) -> SensorMaps {
    let n = params.arms.len();
    let mut offsets = Vec::with_capacity(n);
    for a in &params.arms {
        let (off, src) = match (a.sensor_in_ee, a.offset_source) {
            (Some(o), s) => (o, s),
            (None, _) => match tf_sensor_offset(rec, &a.name) {
                Some(o) => (o, OffsetSource::Tf),
                None => {
                    warnings.push(format!(
                        "{}: sensor -> end-effector offset unknown (no URDF links in the \
                         parameters, no {}/{} in {}): identity assumed",
                        a.name,
                        frames::arm_ft_sensor(&a.name),
                        frames::arm_ee(&a.name),
                        coop_graph::topics::TF
                    ));
                    (Isometry3::identity(), OffsetSource::Identity)
                }
            },
        };
        offsets.push((off, src));
    }
    let used: Vec<(Vector3<f64>, UnitQuaternion<f64>)> = params
        .arms
        .iter()
        .map(|a| match (cfg.use_true_grasp, a.true_rho, a.true_eta) {
            (true, Some(r), Some(e)) => (r, e),
            _ => (a.rho, a.eta),
        })
        .collect();
    if cfg.use_true_grasp && params.arms.iter().any(|a| a.true_eta.is_none()) {
        warnings
            .push("true grasps asked for but not known for every arm: estimates used there".into());
    }
    let maps = used
        .iter()
        .zip(&offsets)
        .map(|((_, eta), (o, _))| (*eta, *o))
        .collect();
    let rho = used.iter().map(|u| u.0).collect();
    SensorMaps { offsets, maps, rho }
}

/// The name of an offset source as the report writes it (`params`, `urdf`, `tf`, `identity`).
pub(super) fn offset_source_name(src: OffsetSource) -> String {
    serde_json::to_value(src)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

/// The report's description of the wrench transform: which grasps, which offsets for which arms.
pub(super) fn wrench_transform_text(
    params: &TeamParams,
    offsets: &[(Isometry3<f64>, OffsetSource)],
    use_true_grasp: bool,
) -> String {
    let mut by: BTreeMap<String, Vec<&str>> = BTreeMap::new();
    for (a, (_, s)) in params.arms.iter().zip(offsets) {
        by.entry(offset_source_name(*s)).or_default().push(&a.name);
    }
    let srcs: Vec<String> = by
        .iter()
        .map(|(k, v)| format!("{k}: {}", v.join(", ")))
        .collect();
    format!(
        "f^o = R_os f_s, tau^o = R_os tau_s + (R_oe p_es) x f^o with R_oe = R(eta_i) \
         ({} grasp orientation; the same grasps' rho_i in (25)) and T_es = sensor frame in \
         the end-effector frame ({}); reference point moved from the sensor origin to the \
         grasp point",
        if use_true_grasp { "true" } else { "estimated" },
        srcs.join("; ")
    )
}

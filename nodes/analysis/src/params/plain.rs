//! The plain analysis file: `arms: [{name, arm_id, rho, eta, true_rho, true_eta, platform,
//! sensor_to_ee: {xyz, rpy}, urdf, root_link, tip_link, sensor_link}]`, `ts`, `object_mass`.

use std::collections::BTreeMap;
use std::path::Path;

use serde_yaml::Value;

use super::yaml::{flatten, floats, quat_wxyz, resolve, sensor_offset, string, vec3};
use super::{Partial, TeamParams};
use crate::errors::AnalysisError;

/// Reads a plain analysis file (`arms: [{name, rho, eta, ...}]`, `ts`, `object_mass`) into
/// `arms` and `tp`.
pub(super) fn read_plain(
    file: &Path,
    doc: &Value,
    arms: &mut BTreeMap<String, Partial>,
    tp: &mut TeamParams,
) -> Result<(), AnalysisError> {
    if let Some(ts) = doc.get("ts").and_then(|v| v.as_f64()) {
        tp.ts = Some(ts);
    }
    if let Some(m) = doc.get("object_mass").and_then(|v| v.as_f64()) {
        tp.object_mass = Some(m);
    }
    let list = doc
        .get("arms")
        .and_then(|a| a.as_sequence())
        .ok_or_else(|| {
            AnalysisError::params(
                file,
                "arms",
                "expected a list of arms (or a ROS 2 parameter file with ros__parameters)",
            )
        })?;
    for (i, a) in list.iter().enumerate() {
        let mut flat = BTreeMap::new();
        flatten("", a, &mut flat);
        let el = |k: &str| format!("arms[{i}].{k}");
        let name = flat
            .get("name")
            .and_then(string)
            .ok_or_else(|| AnalysisError::params(file, el("name"), "missing"))?;
        let p = arms.entry(name).or_default();
        for (k, v) in &flat {
            match k.as_str() {
                "arm_id" => p.arm_id = v.as_u64().map(|x| x as u32),
                "platform" => p.platform = string(v),
                "rho" => p.rho = Some(vec3(file, &el(k), v)?),
                "eta" => p.eta = Some(quat_wxyz(file, &el(k), &floats(file, &el(k), v, Some(4))?)?),
                "true_rho" => p.true_rho = Some(vec3(file, &el(k), v)?),
                "true_eta" => {
                    p.true_eta = Some(quat_wxyz(file, &el(k), &floats(file, &el(k), v, Some(4))?)?)
                }
                "urdf" => p.urdf = string(v).map(|s| resolve(file, &s)),
                "root_link" => p.root_link = string(v),
                "tip_link" => p.tip_link = string(v),
                "sensor_link" => p.sensor_link = string(v),
                _ => {}
            }
        }
        if let Some(off) = sensor_offset(file, "sensor_to_ee", &flat)? {
            p.sensor_in_ee = Some(off);
        }
    }
    Ok(())
}

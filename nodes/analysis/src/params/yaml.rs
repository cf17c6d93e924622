//! Reading YAML values of a parameter file: nested maps flattened to dotted keys, lists of
//! numbers, vectors, (w, x, y, z) quaternions, strings, paths relative to the file, sensor offsets.
//! Errors name the file and the element.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde_yaml::Value;

use crate::errors::AnalysisError;

/// Flattens nested maps into `out` with dotted keys (`grasp: {rho: ..}` -> `grasp.rho`).
pub(super) fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    if let Value::Mapping(m) = v {
        for (k, val) in m {
            let key = match k {
                Value::String(s) => s.clone(),
                other => serde_yaml::to_string(other)
                    .unwrap_or_default()
                    .trim()
                    .to_string(),
            };
            let full = if prefix.is_empty() {
                key
            } else {
                format!("{prefix}.{key}")
            };
            if matches!(val, Value::Mapping(_)) {
                flatten(&full, val, out);
            } else {
                out.insert(full, val.clone());
            }
        }
    }
}

/// A list of numbers (of length `n` if given).
pub(super) fn floats(
    file: &Path,
    el: &str,
    v: &Value,
    n: Option<usize>,
) -> Result<Vec<f64>, AnalysisError> {
    let seq = v
        .as_sequence()
        .ok_or_else(|| AnalysisError::params(file, el, "expected a list of numbers"))?;
    let out: Option<Vec<f64>> = seq.iter().map(|x| x.as_f64()).collect();
    let out = out.ok_or_else(|| AnalysisError::params(file, el, "expected numbers only"))?;
    if let Some(n) = n {
        if out.len() != n {
            return Err(AnalysisError::params(
                file,
                el,
                format!("expected {n} numbers, got {}", out.len()),
            ));
        }
    }
    Ok(out)
}

/// Quaternion from (w, x, y, z); must not be zero.
pub fn quat_wxyz(file: &Path, el: &str, q: &[f64]) -> Result<UnitQuaternion<f64>, AnalysisError> {
    let qq = Quaternion::new(q[0], q[1], q[2], q[3]);
    if qq.norm() < 1e-9 {
        return Err(AnalysisError::params(file, el, "zero quaternion"));
    }
    Ok(UnitQuaternion::from_quaternion(qq))
}

/// A vector of three numbers.
pub(super) fn vec3(file: &Path, el: &str, v: &Value) -> Result<Vector3<f64>, AnalysisError> {
    let f = floats(file, el, v, Some(3))?;
    Ok(Vector3::new(f[0], f[1], f[2]))
}

/// A string value.
pub(super) fn string(v: &Value) -> Option<String> {
    v.as_str().map(|s| s.to_string())
}

/// Resolves a path given in a parameter file: as given (absolute or relative to the working
/// directory), else relative to the file's folder and its ancestors.
pub(super) fn resolve(file: &Path, p: &str) -> PathBuf {
    let pb = PathBuf::from(p);
    if pb.is_absolute() || pb.exists() {
        return pb;
    }
    let mut dir = file.parent();
    while let Some(d) = dir {
        let c = d.join(&pb);
        if c.exists() {
            return c;
        }
        dir = d.parent();
    }
    pb
}

/// The offset `{el}.xyz` (m) with `{el}.rpy` (rad, default zero) of a flattened map, if given.
pub(super) fn sensor_offset(
    file: &Path,
    el: &str,
    v: &BTreeMap<String, Value>,
) -> Result<Option<Isometry3<f64>>, AnalysisError> {
    let xyz = match v.get(&format!("{el}.xyz")) {
        Some(x) => vec3(file, &format!("{el}.xyz"), x)?,
        None => return Ok(None),
    };
    let rpy = match v.get(&format!("{el}.rpy")) {
        Some(x) => vec3(file, &format!("{el}.rpy"), x)?,
        None => Vector3::zeros(),
    };
    Ok(Some(Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
    )))
}

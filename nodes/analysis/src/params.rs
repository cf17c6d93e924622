//! Team parameters the analysis needs: per arm the estimated grasp (rho_i, eta_i) the controller
//! used, optionally the true grasp, the sensor -> end-effector offset (explicit, or from the URDF
//! chain `sensor_link` -> `tip_link`), and the arm model for forward kinematics of the joint
//! reference.
//!
//! Two file formats are accepted (several files merge in order, later wins):
//! * ROS 2 parameter files (`/**: ros__parameters:`, node sections `/arm1/arm:`), as the suite's
//!   `params/paper_*.yaml`: an arm is a section with `grasp.rho`; its namespace is the section
//!   name without the node name; `/**` sections are defaults for every node. The sim bridge's
//!   `team.arms` + `world.grasp_rho` / `world.grasp_eta` give the true grasps.
//! * A plain analysis file: `arms: [{name, arm_id, rho, eta, true_rho, true_eta, platform,
//!   sensor_to_ee: {xyz, rpy}, urdf, root_link, tip_link, sensor_link}]`, `ts`, `object_mass`.
//!
//! Quaternions are written (w, x, y, z) as in the paper. Nested maps and dotted keys are the same
//! (`grasp: {rho: ..}` == `grasp.rho: ..`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_yaml::Value;

use crate::errors::AnalysisError;

/// Where the sensor -> end-effector offset came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OffsetSource {
    Params,
    Urdf,
    Tf,
    /// Not known: identity assumed (wrenches taken as if measured at the end effector).
    Identity,
}

/// One arm.
#[derive(Debug, Clone)]
pub struct ArmParams {
    /// Namespace, e.g. `arm1`.
    pub name: String,
    /// 1-based paper index.
    pub arm_id: u32,
    pub platform: Option<String>,
    /// Estimated grasp point (object frame, m).
    pub rho: Vector3<f64>,
    /// Estimated end-effector orientation in the object frame, `R_oi`.
    pub eta: UnitQuaternion<f64>,
    pub true_rho: Option<Vector3<f64>>,
    pub true_eta: Option<UnitQuaternion<f64>>,
    /// Pose of the sensor frame in the end-effector frame `T_ee<-sensor`.
    pub sensor_in_ee: Option<Isometry3<f64>>,
    pub offset_source: OffsetSource,
    pub urdf: Option<PathBuf>,
    pub root_link: Option<String>,
    pub tip_link: Option<String>,
    pub sensor_link: Option<String>,
}

/// The team.
#[derive(Debug, Clone, Default)]
pub struct TeamParams {
    pub arms: Vec<ArmParams>,
    pub ts: Option<f64>,
    pub object_mass: Option<f64>,
    /// Files read.
    pub files: Vec<PathBuf>,
}

fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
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

fn floats(file: &Path, el: &str, v: &Value, n: Option<usize>) -> Result<Vec<f64>, AnalysisError> {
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

fn vec3(file: &Path, el: &str, v: &Value) -> Result<Vector3<f64>, AnalysisError> {
    let f = floats(file, el, v, Some(3))?;
    Ok(Vector3::new(f[0], f[1], f[2]))
}

fn string(v: &Value) -> Option<String> {
    v.as_str().map(|s| s.to_string())
}

/// Resolves a path given in a parameter file: as given (absolute or relative to the working
/// directory), else relative to the file's folder and its ancestors.
fn resolve(file: &Path, p: &str) -> PathBuf {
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

#[derive(Default, Clone)]
struct Partial {
    arm_id: Option<u32>,
    platform: Option<String>,
    rho: Option<Vector3<f64>>,
    eta: Option<UnitQuaternion<f64>>,
    true_rho: Option<Vector3<f64>>,
    true_eta: Option<UnitQuaternion<f64>>,
    sensor_in_ee: Option<Isometry3<f64>>,
    urdf: Option<PathBuf>,
    root_link: Option<String>,
    tip_link: Option<String>,
    sensor_link: Option<String>,
}

fn sensor_offset(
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

impl TeamParams {
    /// Reads and merges parameter files (see the module docs).
    pub fn from_files(files: &[PathBuf]) -> Result<TeamParams, AnalysisError> {
        let mut arms: BTreeMap<String, Partial> = BTreeMap::new();
        let mut tp = TeamParams {
            files: files.to_vec(),
            ..Default::default()
        };
        for file in files {
            let text =
                std::fs::read_to_string(file).map_err(|e| AnalysisError::io(file, "read", e))?;
            let doc: Value = serde_yaml::from_str(&text)
                .map_err(|e| AnalysisError::params(file, "document", format!("not YAML: {e}")))?;
            let Value::Mapping(top) = &doc else {
                return Err(AnalysisError::params(
                    file,
                    "document",
                    "expected a mapping",
                ));
            };
            let is_ros = top.values().any(|v| v.get("ros__parameters").is_some());
            if is_ros {
                Self::read_ros(file, top, &mut arms, &mut tp)?;
            } else {
                Self::read_plain(file, &doc, &mut arms, &mut tp)?;
            }
        }
        for (name, p) in arms {
            if p.rho.is_none() && p.eta.is_none() {
                // known only from the world file (truth) or the sim bridge: not analysed
                continue;
            }
            let (Some(rho), Some(eta)) = (p.rho, p.eta) else {
                return Err(AnalysisError::params(
                    tp.files.last().cloned().unwrap_or_default(),
                    format!("arm {name}"),
                    "needs both grasp.rho and grasp.eta",
                ));
            };
            let arm_id = p.arm_id.unwrap_or_else(|| {
                name.trim_start_matches(|c: char| !c.is_ascii_digit())
                    .parse()
                    .unwrap_or(0)
            });
            tp.arms.push(ArmParams {
                name,
                arm_id,
                platform: p.platform,
                rho,
                eta,
                true_rho: p.true_rho,
                true_eta: p.true_eta,
                offset_source: if p.sensor_in_ee.is_some() {
                    OffsetSource::Params
                } else {
                    OffsetSource::Identity
                },
                sensor_in_ee: p.sensor_in_ee,
                urdf: p.urdf,
                root_link: p.root_link,
                tip_link: p.tip_link,
                sensor_link: p.sensor_link,
            });
        }
        tp.arms
            .sort_by(|a, b| (a.arm_id, &a.name).cmp(&(b.arm_id, &b.name)));
        Ok(tp)
    }

    fn read_plain(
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
                    "eta" => {
                        p.eta = Some(quat_wxyz(file, &el(k), &floats(file, &el(k), v, Some(4))?)?)
                    }
                    "true_rho" => p.true_rho = Some(vec3(file, &el(k), v)?),
                    "true_eta" => {
                        p.true_eta =
                            Some(quat_wxyz(file, &el(k), &floats(file, &el(k), v, Some(4))?)?)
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

    fn read_ros(
        file: &Path,
        top: &serde_yaml::Mapping,
        arms: &mut BTreeMap<String, Partial>,
        tp: &mut TeamParams,
    ) -> Result<(), AnalysisError> {
        // defaults for every node (`/**`), then each node section on top
        let mut defaults = BTreeMap::new();
        let mut sections: Vec<(String, BTreeMap<String, Value>)> = Vec::new();
        for (k, v) in top {
            let Some(name) = k.as_str() else { continue };
            let Some(params) = v.get("ros__parameters") else {
                continue;
            };
            let mut flat = BTreeMap::new();
            flatten("", params, &mut flat);
            if name == "/**" || name == "**" {
                defaults.extend(flat);
            } else {
                sections.push((name.to_string(), flat));
            }
        }
        let get_f = |m: &BTreeMap<String, Value>, k: &str| {
            m.get(k)
                .or_else(|| defaults.get(k))
                .and_then(|v| v.as_f64())
        };
        for (name, flat) in &sections {
            let mut all = defaults.clone();
            all.extend(flat.clone());
            if let Some(ts) = get_f(flat, "ts") {
                tp.ts = Some(ts);
            }
            if let Some(m) = all.get("object.mass").and_then(|v| v.as_f64()) {
                tp.object_mass = Some(m);
            }
            let el = |k: &str| format!("{name}.ros__parameters.{k}");
            let is_arm = flat
                .get("grasp.rho")
                .and_then(|v| v.as_sequence())
                .is_some_and(|s| s.len() == 3);
            if is_arm {
                // namespace: the section name without its last component (the node name)
                let trimmed = name.trim_start_matches('/');
                let ns = match trimmed.rsplit_once('/') {
                    Some((ns, _node)) => ns.to_string(),
                    None => trimmed.to_string(),
                };
                let p = arms.entry(ns).or_default();
                for (k, v) in &all {
                    match k.as_str() {
                        "arm_id" => p.arm_id = v.as_u64().map(|x| x as u32),
                        "platform" => p.platform = string(v),
                        "grasp.rho" => p.rho = Some(vec3(file, &el(k), v)?),
                        "grasp.eta" => {
                            p.eta =
                                Some(quat_wxyz(file, &el(k), &floats(file, &el(k), v, Some(4))?)?)
                        }
                        "urdf" => p.urdf = string(v).map(|s| resolve(file, &s)),
                        "root_link" => p.root_link = string(v),
                        "tip_link" => p.tip_link = string(v),
                        "sensor_link" => p.sensor_link = string(v),
                        _ => {}
                    }
                }
            }
            // the sim bridge's world file (coop_world::WorldConfig): true grasps by arm name
            if let Some(wf) = all.get("world_file").and_then(string) {
                let wpath = resolve(file, &wf);
                let text = std::fs::read_to_string(&wpath)
                    .map_err(|e| AnalysisError::io(&wpath, "read (world_file)", e))?;
                let doc: Value = serde_yaml::from_str(&text).map_err(|e| {
                    AnalysisError::params(&wpath, "document", format!("not YAML: {e}"))
                })?;
                if let Some(list) = doc.get("arms").and_then(|a| a.as_sequence()) {
                    for (i, a) in list.iter().enumerate() {
                        let mut fl = BTreeMap::new();
                        flatten("", a, &mut fl);
                        let el = |k: &str| format!("arms[{i}].{k}");
                        let Some(name) = fl.get("name").and_then(string) else {
                            continue;
                        };
                        let p = arms.entry(name).or_default();
                        if let Some(r) = fl.get("grasp.rho") {
                            p.true_rho = Some(vec3(&wpath, &el("grasp.rho"), r)?);
                        }
                        if let Some(e) = fl.get("grasp.eta") {
                            p.true_eta = Some(quat_wxyz(
                                &wpath,
                                &el("grasp.eta"),
                                &floats(&wpath, &el("grasp.eta"), e, Some(4))?,
                            )?);
                        }
                    }
                }
            }
            // the sim bridge's true grasps as flat parameters
            if let (Some(team), Some(rho)) = (all.get("team.arms"), all.get("world.grasp_rho")) {
                let team: Vec<String> = team
                    .as_sequence()
                    .map(|s| s.iter().filter_map(string).collect())
                    .unwrap_or_default();
                let n = team.len();
                let rho = floats(file, &el("world.grasp_rho"), rho, Some(3 * n))?;
                let eta = match all.get("world.grasp_eta") {
                    Some(e) => Some(floats(file, &el("world.grasp_eta"), e, Some(4 * n))?),
                    None => None,
                };
                for (i, arm) in team.iter().enumerate() {
                    let p = arms
                        .entry(arm.trim_start_matches('/').to_string())
                        .or_default();
                    p.true_rho = Some(Vector3::new(rho[3 * i], rho[3 * i + 1], rho[3 * i + 2]));
                    if let Some(e) = &eta {
                        p.true_eta = Some(quat_wxyz(
                            file,
                            &el("world.grasp_eta"),
                            &e[4 * i..4 * i + 4],
                        )?);
                    }
                }
            }
        }
        Ok(())
    }

    /// Adds or overrides one arm's estimate from the command line (`arm4` with rho and/or eta).
    pub fn set_estimate(
        &mut self,
        name: &str,
        rho: Option<Vector3<f64>>,
        eta: Option<UnitQuaternion<f64>>,
    ) -> Result<(), AnalysisError> {
        if let Some(a) = self.arms.iter_mut().find(|a| a.name == name) {
            if let Some(r) = rho {
                a.rho = r;
            }
            if let Some(e) = eta {
                a.eta = e;
            }
            return Ok(());
        }
        let (Some(rho), Some(eta)) = (rho, eta) else {
            return Err(AnalysisError::Args {
                arg: format!("--rho/--eta {name}"),
                reason: "an arm not in the parameter files needs both --rho and --eta".into(),
            });
        };
        let arm_id = name
            .trim_start_matches(|c: char| !c.is_ascii_digit())
            .parse()
            .unwrap_or(0);
        self.arms.push(ArmParams {
            name: name.to_string(),
            arm_id,
            platform: None,
            rho,
            eta,
            true_rho: None,
            true_eta: None,
            sensor_in_ee: None,
            offset_source: OffsetSource::Identity,
            urdf: None,
            root_link: None,
            tip_link: None,
            sensor_link: None,
        });
        self.arms
            .sort_by(|a, b| (a.arm_id, &a.name).cmp(&(b.arm_id, &b.name)));
        Ok(())
    }

    /// Fills the sensor -> end-effector offsets from the URDF where the parameters name the
    /// URDF and both links and no explicit offset is given.
    pub fn resolve_offsets_from_urdf(&mut self) -> Result<(), AnalysisError> {
        for a in &mut self.arms {
            if a.sensor_in_ee.is_some() {
                continue;
            }
            let (Some(urdf), Some(root), Some(tip), Some(sensor)) =
                (&a.urdf, &a.root_link, &a.tip_link, &a.sensor_link)
            else {
                continue;
            };
            let model = coop_model::Model::from_urdf_chain(urdf, root, tip).map_err(|e| {
                AnalysisError::params(urdf, format!("arm {}", a.name), e.to_string())
            })?;
            a.sensor_in_ee = Some(fixed_offset(&model, sensor, tip).map_err(|r| {
                AnalysisError::params(urdf, format!("arm {} sensor_link/tip_link", a.name), r)
            })?);
            a.offset_source = OffsetSource::Urdf;
        }
        Ok(())
    }
}

/// `T_tip<-sensor` for two frames rigidly attached to the same body of a model.
pub fn fixed_offset(
    model: &coop_model::Model,
    sensor: &str,
    tip: &str,
) -> Result<Isometry3<f64>, String> {
    let fs = model
        .frame_id(sensor)
        .ok_or_else(|| format!("no link `{sensor}` in the chain"))?;
    let ft = model
        .frame_id(tip)
        .ok_or_else(|| format!("no link `{tip}` in the chain"))?;
    let (s, t) = (&model.frames()[fs], &model.frames()[ft]);
    if s.parent != t.parent {
        return Err(format!(
            "`{sensor}` and `{tip}` are not on the same rigid body (a joint moves between them)"
        ));
    }
    Ok(t.placement.to_isometry().inverse() * s.placement.to_isometry())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "coop_analysis_params_{name}_{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn ros_params_file_with_defaults_nesting_and_truth() {
        let d = tmp("ros");
        let f = write(
            &d,
            "v.yaml",
            r#"
/**:
  ros__parameters:
    ts: 0.001
    object:
      mass: 3.2
/arm1/arm:
  ros__parameters:
    arm_id: 1
    platform: platform1
    grasp.rho: [0.39, -0.24, 0.0]
    grasp.eta: [0.0, 0.0, 0.0, 1.0]
/arm4/arm:
  ros__parameters:
    arm_id: 4
    grasp:
      rho: [-0.39, 0.28, 0.0]
      eta: [0.999, 0.0, 0.0, 0.0436]
/sim_bridge:
  ros__parameters:
    team.arms: [arm1, arm4]
    world.grasp_rho: [0.39, -0.24, 0.0, -0.39, 0.28, 0.0]
    world.grasp_eta: [0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]
"#,
        );
        let tp = TeamParams::from_files(&[f]).unwrap();
        assert_eq!(tp.ts, Some(0.001));
        assert_eq!(tp.object_mass, Some(3.2));
        assert_eq!(tp.arms.len(), 2);
        assert_eq!(tp.arms[0].name, "arm1");
        assert_eq!(tp.arms[1].arm_id, 4);
        assert!((tp.arms[1].eta.angle().to_degrees() - 4.998).abs() < 0.01);
        assert_eq!(tp.arms[1].true_eta.unwrap().angle(), 0.0);
        assert_eq!(tp.arms[0].platform.as_deref(), Some("platform1"));
    }

    #[test]
    fn the_suites_paper_variant_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let f = root.join("params/paper_biased.yaml");
        if !f.exists() {
            panic!("{} is missing", f.display());
        }
        let mut tp = TeamParams::from_files(&[f]).unwrap();
        tp.resolve_offsets_from_urdf().unwrap();
        let names: Vec<&str> = tp.arms.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["arm1", "arm2", "arm3", "arm4"]);
        assert_eq!(tp.ts, Some(0.001));
        let a4 = &tp.arms[3];
        assert!((a4.eta.angle().to_degrees() - 4.998).abs() < 0.01);
        // the truth comes from the sim bridge's world file
        assert!(a4.true_eta.unwrap().angle() < 1e-12);
        assert_eq!(a4.offset_source, OffsetSource::Urdf);
        assert!((a4.sensor_in_ee.unwrap().translation.vector.norm() - 0.135).abs() < 1e-9);
        assert_eq!(a4.platform.as_deref(), Some("platform2"));
    }

    #[test]
    fn plain_file_and_errors_name_the_element() {
        let d = tmp("plain");
        let f = write(
            &d,
            "a.yaml",
            "arms:\n  - {name: arm2, rho: [0.39, 0.24, 0], eta: [0, 0, 0, 1], sensor_to_ee: {xyz: [0, 0, -0.135]}}\n",
        );
        let tp = TeamParams::from_files(&[f]).unwrap();
        assert_eq!(tp.arms[0].arm_id, 2);
        assert_eq!(tp.arms[0].offset_source, OffsetSource::Params);
        let bad = write(
            &d,
            "b.yaml",
            "arms:\n  - {name: arm2, rho: [0.39, 0.24], eta: [0, 0, 0, 1]}\n",
        );
        let e = TeamParams::from_files(&[bad]).unwrap_err().to_string();
        assert!(
            e.contains("b.yaml") && e.contains("arms[0].rho") && e.contains("expected 3"),
            "{e}"
        );
        let zero = write(
            &d,
            "c.yaml",
            "arms:\n  - {name: arm2, rho: [0, 0, 0], eta: [0, 0, 0, 0]}\n",
        );
        let e = TeamParams::from_files(&[zero]).unwrap_err().to_string();
        assert!(e.contains("zero quaternion"), "{e}");
    }

    #[test]
    fn urdf_offset_of_the_suite_arms() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../urdf/robot2.urdf");
        let model = coop_model::Model::from_urdf_chain(&root, "base_link", "left_lwr_ee").unwrap();
        let t = fixed_offset(&model, "left_lwr_ft_sensor", "left_lwr_ee").unwrap();
        // flange->sensor (0,0,0.015), flange->ee (0,0,0.15) rotated -90 deg about y:
        // sensor origin in the ee frame: R_y(-90)^T (0,0,-0.135) = (-0.135, 0, 0) (behind the
        // tool centre point along the approach axis x of the ee frame)
        assert!(
            (t.translation.vector - Vector3::new(-0.135, 0.0, 0.0)).norm() < 1e-12,
            "{t}"
        );
        assert!((t.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}

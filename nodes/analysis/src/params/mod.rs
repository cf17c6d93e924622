//! Team parameters the analysis needs: per arm the estimated grasp (rho_i, eta_i) the controller
//! used, optionally the true grasp, the sensor -> end-effector offset (explicit, or from the URDF
//! chain `sensor_link` -> `tip_link`), and the arm model for forward kinematics of the joint
//! reference.
//!
//! Two file formats are accepted (several files merge in order, later wins):
//! * ROS 2 parameter files (`/**: ros__parameters:`, node sections `/arm1/arm:`), as the suite's
//!   `params/paper_*.yaml`: an arm is a section with `grasp.rho`; its namespace is the section
//!   name without the node name; `/**` sections are defaults for every node. The sim bridge's
//!   `world_file` (or `team.arms` + `world.grasp_rho` / `world.grasp_eta`) gives the true grasps;
//!   [`TeamParams::from_files_with_world`] reads another world file instead (`--world-file`).
//!   A world file is read by `coop_world` ([`coop_world::WorldConfig::from_yaml_file`]), reseeded
//!   and with imperfections made ideal as the run's sim bridge was ([`WorldOptions`]: its
//!   `world.seed`, `world.ideal`); the true grasps are [`coop_world::WorldConfig::true_grasp`].
//! * A plain analysis file: `arms: [{name, arm_id, rho, eta, true_rho, true_eta, platform,
//!   sensor_to_ee: {xyz, rpy}, urdf, root_link, tip_link, sensor_link}]`, `ts`, `object_mass`.
//!
//! Quaternions are written (w, x, y, z) as in the paper. Nested maps and dotted keys are the same
//! (`grasp: {rho: ..}` == `grasp.rho: ..`).

mod plain;
mod ros;
mod urdf;
mod yaml;

pub use urdf::fixed_offset;
pub use yaml::quat_wxyz;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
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
    /// The sim bridge's world file the true grasps came from (the last one read, or the
    /// override of [`TeamParams::from_files_with_world`]).
    pub world_file: Option<PathBuf>,
    /// The seed the world file's true grasps were computed with (the [`WorldOptions::seed`], else
    /// the file's `seed`); `None` without a world file.
    pub world_seed: Option<u64>,
    /// The imperfections made ideal ([`WorldOptions::ideal`]), by name.
    pub world_ideal: Vec<String>,
}

/// How the run's sim bridge changed its world file (its parameters `world.seed`, `world.ideal`):
/// the true grasps are taken from the world as it ran.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WorldOptions {
    /// The seed instead of the file's (`world.seed`; `None`: the file's).
    pub seed: Option<u64>,
    /// Imperfections replaced by their ideal counterparts (`world.ideal`), in order.
    pub ideal: Vec<coop_world::imperfection::Imperfection>,
}

/// What the files said of one arm so far.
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

/// The paper index of an arm named `armI` (0 if the name holds no number).
fn arm_id_of(name: &str) -> u32 {
    name.trim_start_matches(|c: char| !c.is_ascii_digit())
        .parse()
        .unwrap_or(0)
}

/// Arms in paper-index order (then by name).
fn sort_arms(arms: &mut [ArmParams]) {
    arms.sort_by(|a, b| (a.arm_id, &a.name).cmp(&(b.arm_id, &b.name)));
}

impl TeamParams {
    /// Reads and merges parameter files (see the module docs).
    pub fn from_files(files: &[PathBuf]) -> Result<TeamParams, AnalysisError> {
        Self::from_files_with_world(files, None)
    }

    /// As [`TeamParams::from_files`], with `world_file` (if given) as the sim bridge's world file
    /// instead of the parameter files' `world_file` (which is then not read): the true grasps come
    /// from it, after every file. A `world_file` that does not exist is an error naming it.
    pub fn from_files_with_world(
        files: &[PathBuf],
        world_file: Option<&Path>,
    ) -> Result<TeamParams, AnalysisError> {
        Self::from_files_with_world_options(files, world_file, &WorldOptions::default())
    }

    /// As [`TeamParams::from_files_with_world`], with the world file (the override or the params
    /// file's) reseeded and made ideal by `opts` before its true grasps are taken. A world file
    /// that does not parse is an error naming it and the reason.
    pub fn from_files_with_world_options(
        files: &[PathBuf],
        world_file: Option<&Path>,
        opts: &WorldOptions,
    ) -> Result<TeamParams, AnalysisError> {
        if let Some(w) = world_file {
            if !w.is_file() {
                return Err(AnalysisError::params(
                    w,
                    "world_file",
                    "no such file (--world-file)",
                ));
            }
        }
        let mut arms: BTreeMap<String, Partial> = BTreeMap::new();
        let mut tp = TeamParams {
            files: files.to_vec(),
            world_ideal: opts.ideal.iter().map(|i| i.name().to_string()).collect(),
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
                ros::read_ros(file, top, &mut arms, &mut tp, world_file, opts)?;
            } else {
                plain::read_plain(file, &doc, &mut arms, &mut tp)?;
            }
        }
        if let Some(w) = world_file {
            tp.world_seed = Some(ros::read_world_file(w, opts, &mut arms)?);
            tp.world_file = Some(w.to_path_buf());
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
            let arm_id = p.arm_id.unwrap_or_else(|| arm_id_of(&name));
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
        sort_arms(&mut tp.arms);
        Ok(tp)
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
        let arm_id = arm_id_of(name);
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
        sort_arms(&mut self.arms);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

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
    fn world_file_override_replaces_the_params_world_file() {
        let d = tmp("world");
        // the suite's ideal world file (coop_world reads it whole), arm 4's grasp replaced
        let paper = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../params/world_paper.yaml"),
        )
        .unwrap();
        let world = |name: &str, eta4: &str| {
            let arm4 = "grasp: {rho: [-0.39, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}";
            assert!(paper.contains(arm4));
            write(
                &d,
                name,
                &paper.replace(
                    arm4,
                    &format!("grasp: {{rho: [-0.39, 0.28, 0.0], eta: {eta4}}}"),
                ),
            )
        };
        let ideal = world("world_ideal.yaml", "[1.0, 0.0, 0.0, 0.0]");
        // a different truth for arm 4 (5 deg about z), to see which file was read
        let hw = world("world_x_hardware.yaml", "[0.999, 0.0, 0.0, 0.0436]");
        let params = |wf: &str| {
            write(
                &d,
                "p.yaml",
                &format!(
                    "/arm1/arm:\n  ros__parameters:\n    grasp.rho: [0.39, -0.24, 0.0]\n    grasp.eta: [0.0, 0.0, 0.0, 1.0]\n/arm4/arm:\n  ros__parameters:\n    grasp.rho: [-0.39, 0.28, 0.0]\n    grasp.eta: [1.0, 0.0, 0.0, 0.0]\n/sim_bridge:\n  ros__parameters:\n    world_file: {wf}\n"
                ),
            )
        };
        let p = params(&ideal.display().to_string());
        let tp = TeamParams::from_files(std::slice::from_ref(&p)).unwrap();
        assert_eq!(tp.world_file.as_deref(), Some(ideal.as_path()));
        assert!(tp.arms[1].true_eta.unwrap().angle() < 1e-12);
        let tp = TeamParams::from_files_with_world(std::slice::from_ref(&p), Some(&hw)).unwrap();
        assert_eq!(tp.world_file.as_deref(), Some(hw.as_path()));
        assert!((tp.arms[1].true_eta.unwrap().angle().to_degrees() - 4.998).abs() < 0.01);
        assert_eq!(
            crate::schema::profile_of_world_file(tp.world_file.as_deref()),
            "hardware"
        );
        // the params file's world_file is not read at all with an override (it may be gone)
        let p = params("gone/world.yaml");
        assert!(TeamParams::from_files(std::slice::from_ref(&p)).is_err());
        let tp = TeamParams::from_files_with_world(std::slice::from_ref(&p), Some(&ideal)).unwrap();
        assert_eq!(tp.world_file.as_deref(), Some(ideal.as_path()));
        // an override that does not exist: an error naming it
        let missing = d.join("no_such_world_hardware.yaml");
        let e = TeamParams::from_files_with_world(&[p], Some(&missing))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&missing.display().to_string()) && e.contains("no such file"),
            "{e}"
        );
    }

    #[test]
    fn true_grasps_from_coop_world_seeded_and_made_ideal() {
        use coop_world::imperfection::Imperfection;
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let params = root.join("params/paper_unbiased.yaml");
        let hw = root.join("params/world_paper_hardware.yaml");
        let cfg = coop_world::WorldConfig::from_yaml_file(&hw).unwrap();
        let read = |opts: &WorldOptions| {
            TeamParams::from_files_with_world_options(
                std::slice::from_ref(&params),
                Some(&hw),
                opts,
            )
            .unwrap()
        };
        let seeded = |seed: u64| {
            let mut c = cfg.clone();
            c.seed = seed;
            c
        };
        for seed in [None, Some(7)] {
            let tp = read(&WorldOptions {
                seed,
                ideal: vec![],
            });
            let want = seeded(seed.unwrap_or(cfg.seed));
            assert_eq!(tp.world_seed, Some(want.seed));
            assert!(tp.world_ideal.is_empty());
            for a in &tp.arms {
                let i = want.arms.iter().position(|x| x.name == a.name).unwrap();
                let g = want.true_grasp(i);
                assert_eq!(a.true_rho.unwrap(), Vector3::from(g.rho), "{}", a.name);
                let e = quat_wxyz(&hw, "eta", &g.eta).unwrap();
                assert!(a.true_eta.unwrap().angle_to(&e) < 1e-12, "{}", a.name);
                // seated: not the file's (measured) grasp
                assert_ne!(g.rho, want.arms[i].grasp.rho, "{}", a.name);
                assert_ne!(a.true_rho.unwrap(), a.rho, "{}", a.name);
            }
        }
        // another seed seats the grippers anew
        let (s1, s7) = (
            read(&WorldOptions::default()),
            read(&WorldOptions {
                seed: Some(7),
                ideal: vec![],
            }),
        );
        assert_ne!(s1.arms[0].true_rho, s7.arms[0].true_rho);
        // seating and jaws made ideal: the true grasps are the file's exactly, whatever the seed
        let tp = read(&WorldOptions {
            seed: Some(7),
            ideal: vec![
                Imperfection::Seating,
                Imperfection::Jaw,
                Imperfection::Wheels,
            ],
        });
        assert_eq!(tp.world_ideal, ["seating", "jaw", "wheels"]);
        for (i, a) in tp.arms.iter().enumerate() {
            assert_eq!(a.true_rho.unwrap(), Vector3::from(cfg.arms[i].grasp.rho));
        }
        // a world file that does not parse: an error naming it and the reason
        let d = tmp("bad_world");
        let bad = write(&d, "world_bad.yaml", "ts: 0.001\nno_such_field: 1\n");
        let e = TeamParams::from_files_with_world(std::slice::from_ref(&params), Some(&bad))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&bad.display().to_string()) && e.contains("no_such_field"),
            "{e}"
        );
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
}

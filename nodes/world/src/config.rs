//! The world as data: a serde-deserialisable [`WorldConfig`] and the paper's team ([`WorldConfig::paper_team`]).
//!
//! A team is N arms on K platforms. Each arm is a serial chain cut out of its robot's URDF from the platform's
//! `base_link` (so the fixed torso mount is part of the chain) to its end-effector link. Another team (two arms
//! on one platform, six arms on three) is another config, no code change.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::errors::WorldError;
use crate::grasp::GraspSpring;
use crate::jaw::JawClosing;
use crate::platform::PlatformDynamics;
use crate::sensor::SensorConfig;
use crate::uncertainty::ArmUncertainty;

/// Whole-world configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Step of `World::step`, s (the paper's Ts = 1 ms).
    #[serde(default = "default_ts")]
    pub ts: f64,
    /// Integration substeps per step.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// Gravity, world frame, m/s^2.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Seed of all noise streams.
    #[serde(default)]
    pub seed: u64,
    /// Warm-up run by `World::new` with the arms holding their initial configuration, s; the clock is reset
    /// to 0 afterwards (0: start unsettled, springs unloaded).
    #[serde(default = "default_settle")]
    pub settle_time: f64,
    /// Directory against which relative URDF paths are resolved (default: the current directory).
    #[serde(default)]
    pub urdf_dir: Option<PathBuf>,
    /// The grasped object.
    pub object: ObjectConfig,
    /// Spring-damper of every grasp.
    #[serde(default)]
    pub grasp_spring: GraspSpring,
    /// Mobile platforms.
    pub platforms: Vec<PlatformConfig>,
    /// Arms.
    pub arms: Vec<ArmConfig>,
    /// Scheduled external wrenches on the object (world time after settling; empty: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub external_wrenches: Vec<crate::disturbance::ExternalWrench>,
    /// How the true grasps lie around the arms' `grasp` (the measured ones), seeded by `seed`
    /// ([`crate::seating`]); none: the true grasps are `grasp` exactly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasp_tolerance: Option<crate::seating::GraspTolerance>,
}

fn default_ts() -> f64 {
    1e-3
}
/// 2 x 0.5 ms: the coupled system (grasp springs 2e4 N/m, 2e2 N m/rad on the wrists) stays stable with a
/// single 1 ms substep up to about 10x the default stiffness, with two up to at least 25x.
fn default_substeps() -> usize {
    2
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
fn default_settle() -> f64 {
    0.5
}
fn default_orientation() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

/// The rigid object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    /// Mass m_o, kg.
    pub mass: f64,
    /// Principal moments of inertia J_o (object frame = principal axes), kg m^2.
    pub inertia: [f64; 3],
    /// Initial position of the centre of mass, world, m.
    pub position: [f64; 3],
    /// Initial orientation (w, x, y, z).
    #[serde(default = "default_orientation")]
    pub orientation: [f64; 4],
    /// Initial linear velocity, world, m/s.
    #[serde(default)]
    pub linear_velocity: [f64; 3],
    /// Initial angular velocity, world, rad/s.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
}

/// One omnidirectional platform (one robot).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    /// Name (e.g. "platform1").
    pub name: String,
    /// Robot description of the platform and its arms.
    pub urdf: PathBuf,
    /// Initial planar pose (x, y, phi) in the world.
    pub pose: [f64; 3],
    /// Wheel actuation.
    #[serde(default)]
    pub dynamics: PlatformDynamics,
}

/// Computed-torque gains (12)-(13), the same for every joint: u = qdd_r + kp (q_r - q) + kd (qd_r - qd).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointGains {
    /// K_P, 1/s^2.
    pub kp: f64,
    /// K_D, 1/s.
    pub kd: f64,
}

impl Default for JointGains {
    /// Critically damped at 50 rad/s.
    fn default() -> Self {
        Self {
            kp: 2500.0,
            kd: 100.0,
        }
    }
}

/// The TRUE grasp of an arm on the object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspConfig {
    /// Grasp point rho* in the object frame, m.
    pub rho: [f64; 3],
    /// Orientation eta* of the end-effector frame in the object frame, (w, x, y, z).
    pub eta: [f64; 4],
}

/// One arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Name (e.g. "arm1").
    pub name: String,
    /// Index of the platform carrying the arm.
    pub platform: usize,
    /// URDF of the chain (default: the platform's).
    #[serde(default)]
    pub urdf: Option<PathBuf>,
    /// Chain root: the platform frame link (`base_link`: origin on the floor, z up, x forward).
    pub root_link: String,
    /// Chain tip: the end-effector (grasp) link.
    pub tip_link: String,
    /// F/T sensor frame link.
    pub sensor_link: String,
    /// The TRUE grasp.
    pub grasp: GraspConfig,
    /// Joint-space gains of the computed-torque tracker.
    #[serde(default)]
    pub gains: JointGains,
    /// Seed configuration of the initial inverse kinematics (empty: zeros).
    #[serde(default)]
    pub initial_guess: Vec<f64>,
    /// Wrist F/T sensor.
    #[serde(default)]
    pub sensor: SensorConfig,
    /// Gripper-closing squeeze: wrench on the end effector by the object, in the end-effector frame at its
    /// origin (force; torque), present from the closed gripper on (the paper's "initial tension").
    #[serde(default)]
    pub grip_closing_wrench: [f64; 6],
    /// How the gripper's closing jaws move the true grasp ([`crate::jaw`]; none: not at all).
    #[serde(default)]
    pub jaw: Option<JawClosing>,
    /// Kinematic uncertainty of the arm's controllers.
    #[serde(default)]
    pub uncertainty: ArmUncertainty,
}

impl WorldConfig {
    /// The TRUE grasp of arm `i`: its `grasp`, seated within `grasp_tolerance` when one is given
    /// ([`crate::seating::GraspTolerance::seat`]), then moved along the closing axis by its jaws when they
    /// are modelled ([`crate::jaw::JawClosing::misalignment`]); both pure functions of the seed and the arm.
    pub fn true_grasp(&self, i: usize) -> GraspConfig {
        let g = self.arms[i].grasp;
        let mut g = match &self.grasp_tolerance {
            Some(t) => t.seat(&g, self.seed, i),
            None => g,
        };
        if let Some(jaw) = &self.arms[i].jaw {
            let eta = crate::grasp::quaternion_wxyz(g.eta);
            let m = jaw.misalignment(self.seed, i);
            let rho = nalgebra::Vector3::from(g.rho) + eta * nalgebra::Vector3::new(0.0, m, 0.0);
            g.rho = rho.into();
        }
        g
    }

    /// Resolves a (possibly relative) URDF path against `urdf_dir`.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        match (&self.urdf_dir, path.is_relative()) {
            (Some(dir), true) => dir.join(path),
            _ => path.to_path_buf(),
        }
    }

    /// URDF of an arm's chain (its own or its platform's).
    pub fn arm_urdf(&self, arm: &ArmConfig) -> Option<PathBuf> {
        let p = match &arm.urdf {
            Some(p) => p.clone(),
            None => self.platforms.get(arm.platform)?.urdf.clone(),
        };
        Some(self.resolve(&p))
    }

    /// Directory of this workspace's `urdf/` (for configs built in code).
    pub fn workspace_urdf_dir() -> PathBuf {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf"))
    }

    /// A world from its YAML text (`file` names it in errors): the format of `params/world_paper.yaml`;
    /// unknown fields are refused. `urdf_dir` is kept as written.
    pub fn from_yaml_str(text: &str, file: &str) -> Result<WorldConfig, WorldError> {
        serde_yaml::from_str(text).map_err(|e| WorldError::File {
            file: PathBuf::from(file),
            reason: e.to_string(),
        })
    }

    /// A world file: [`WorldConfig::from_yaml_str`] of its text, with a relative `urdf_dir` (or none)
    /// taken relative to the file's directory; a file that `extends` others is merged with them first
    /// ([`crate::world_file`]).
    pub fn from_yaml_file(path: &Path) -> Result<WorldConfig, WorldError> {
        let text = std::fs::read_to_string(path).map_err(|e| WorldError::File {
            file: path.to_path_buf(),
            reason: format!("cannot read: {e}"),
        })?;
        let extends = serde_yaml::from_str::<serde_yaml::Value>(&text)
            .ok()
            .is_some_and(|v| v.get(crate::world_file::EXTENDS).is_some());
        if extends {
            let v = crate::world_file::load(path)?;
            return serde_yaml::from_value(v).map_err(|e| WorldError::File {
                file: path.to_path_buf(),
                reason: format!("(merged with what it extends) {e}"),
            });
        }
        let mut cfg = Self::from_yaml_str(&text, &path.display().to_string())?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        cfg.urdf_dir = Some(crate::world_file::urdf_dir_of(
            &dir,
            cfg.urdf_dir.as_deref(),
        ));
        Ok(cfg)
    }

    /// The paper's experiment (section IV; ARCHITECTURE.md, the experiment as data): `params/world_paper.yaml`,
    /// embedded at build time, the one source of the paper's world (its comments name the source of each
    /// value). Object: 1.2 m x 0.8 m frame, 3.2 kg; robot 1 (two iiwa 7) at +x facing -x, robot 2 (two LWR 4+)
    /// at -x facing +x, each platform 0.80 m behind the centre of its two grasps; arm1 = robot 1 left,
    /// arm2 = robot 1 right, arm3 = robot 2 right, arm4 = robot 2 left.
    pub fn paper_team() -> Self {
        Self::paper_team_with_urdf_dir(Self::workspace_urdf_dir())
    }

    /// [`WorldConfig::paper_team`] with the URDFs taken from `dir`.
    pub fn paper_team_with_urdf_dir(dir: impl Into<PathBuf>) -> Self {
        let mut c = Self::from_yaml_str(PAPER_WORLD_YAML, "params/world_paper.yaml")
            .expect("params/world_paper.yaml is a valid world (tested)");
        c.urdf_dir = Some(dir.into());
        c
    }
}

/// The text of `params/world_paper.yaml` ([`WorldConfig::paper_team`]).
pub const PAPER_WORLD_YAML: &str = include_str!("../../../params/world_paper.yaml");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::paper_grasp_estimates;

    #[test]
    fn paper_team_round_trips_through_yaml_and_json() {
        let c = WorldConfig::paper_team();
        let y = serde_yaml::to_string(&c).unwrap();
        let back: WorldConfig = serde_yaml::from_str(&y).unwrap();
        assert_eq!(back, c);
        let j = serde_json::to_string(&c).unwrap();
        let back: WorldConfig = serde_json::from_str(&j).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn the_paper_team_is_the_world_file_and_its_grasps_are_the_papers_estimates() {
        let file = WorldConfig::from_yaml_file(
            &WorldConfig::workspace_urdf_dir().join("../params/world_paper.yaml"),
        )
        .unwrap();
        let mut c = WorldConfig::paper_team();
        c.urdf_dir = file.urdf_dir.clone();
        assert_eq!(c, file);
        // true grasps = the paper's ruler estimates (rho3 with its sign misprint corrected)
        for (a, g) in c.arms.iter().zip(paper_grasp_estimates()) {
            assert_eq!(a.grasp.rho, g.rho, "{}", a.name);
            assert_eq!(a.grasp.eta, g.eta, "{}", a.name);
        }
    }

    #[test]
    fn a_bad_world_file_names_the_file_and_the_reason() {
        let e = WorldConfig::from_yaml_file(Path::new("/nonexistent/w.yaml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/nonexistent/w.yaml") && e.contains("cannot read"),
            "{e}"
        );
        let e = WorldConfig::from_yaml_str("ts: [1", "bad.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.yaml"), "{e}");
    }

    #[test]
    fn paper_team_geometry() {
        let c = WorldConfig::paper_team();
        assert_eq!(c.arms.len(), 4);
        assert_eq!(c.platforms.len(), 2);
        assert!((c.platforms[0].pose[0] - 1.19).abs() < 1e-12);
        assert!((c.platforms[1].pose[0] + 1.19).abs() < 1e-12);
        assert_eq!(c.arms[0].tip_link, "left_iiwa_ee");
        assert_eq!(c.arms[2].tip_link, "right_lwr_ee");
        assert!(c.arm_urdf(&c.arms[3]).unwrap().ends_with("robot2.urdf"));
    }

    #[test]
    fn unknown_field_is_rejected_with_its_name() {
        let y = "object: {mass: 1.0, inertia: [1,1,1], position: [0,0,0], colour: red}\nplatforms: []\narms: []\n";
        let e = serde_yaml::from_str::<WorldConfig>(y)
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
    }
}

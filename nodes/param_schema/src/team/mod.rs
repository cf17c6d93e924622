//! One team description (robots, platforms, arms with their links and grasp estimates, the object),
//! expanded into every node's team parameters, so that a team fact is written once.
//!
//! A team description (`params/teams/<team>.yaml`):
//!
//! ```yaml
//! object:
//!   mass: 3.2                    # kg, the load every arm's gravity compensation shares
//! robots:                        # in order: the sim bridge's team.robots / team.platforms
//!   robot1: {platform: platform1, urdf: urdf/robot1.urdf, root_link: base_link}
//! arms:                          # in order: arm_id 1, 2, ...
//!   arm1:
//!     robot: robot1
//!     side: left                 # the base coordinator takes its arms as [left, right]
//!     tip_link: left_iiwa_ee
//!     sensor_link: left_iiwa_ft_sensor
//!     grasp: {rho: [0.39, -0.24, 0.0], eta: [0.0, 0.0, 0.0, 1.0]}   # the estimate, object frame
//! ```
//!
//! Any mapping may start with `extends: FILE` (relative to the file that names it): the named
//! description, with this mapping's entries merged over it, key by key (a variant changes one arm's
//! estimate and nothing else). An experiment source (`params/experiments/<name>.yaml`) is a ROS 2
//! parameter file with one more top-level key, `team:` (a description's file, or a mapping with
//! `extends:`); [`expand`] writes the team's parameters into each node's section of it ([`Team::facts`]
//! is the one rule of which node gets which fact) and refuses a source that sets one itself.

use std::path::{Path, PathBuf};

use serde_yaml::{Mapping, Value};

use crate::schema::DefaultValue;

mod source;

pub use source::{expand, source_team, source_team_at, SOURCE_KEYS};

/// Why a team description or an experiment source was refused: the file and the reason.
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", file.display())]
pub struct TeamError {
    pub file: PathBuf,
    pub reason: String,
}

pub(crate) fn err(file: &Path, reason: impl Into<String>) -> TeamError {
    TeamError {
        file: file.to_path_buf(),
        reason: reason.into(),
    }
}

/// A robot: one mobile platform and the arms mounted on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: String,
    /// The platform's name (its base coordinator is `/<platform>/base_coordinator`).
    pub platform: String,
    /// The robot's URDF (workspace-relative, as the nodes open it).
    pub urdf: String,
    /// The URDF link every arm's kinematic chain starts from.
    pub root_link: String,
}

/// Which of its robot's arms this is, as the base coordinator orders them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

/// An arm: its robot, links and grasp estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub name: String,
    /// Index into [`Team::robots`].
    pub robot: usize,
    pub side: Side,
    pub tip_link: String,
    pub sensor_link: String,
    /// The estimated grasp point rho_i in the object frame, m (eq. (4)).
    pub rho: [f64; 3],
    /// The estimated grasp orientation eta_i (w, x, y, z) of the object frame's in the gripper's.
    pub eta: [f64; 4],
}

/// A team: its robots, arms (arm_id order) and object.
#[derive(Debug, Clone, PartialEq)]
pub struct Team {
    pub robots: Vec<Robot>,
    pub arms: Vec<Arm>,
    /// The object's mass, kg, as the controllers assume it.
    pub object_mass: f64,
}

/// The team parameters of one node: its section's key and (name, value) pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeFacts {
    /// The node's fully qualified name, the key of its section (`/arm1/arm`).
    pub node: String,
    pub params: Vec<(String, DefaultValue)>,
}

impl Team {
    /// Reads a team description (resolving `extends`).
    pub fn load(path: &Path) -> Result<Team, TeamError> {
        let v = load_resolved(path, 0)?;
        Team::from_value(&v, path)
    }

    /// A team from a resolved description (`file` names it in errors).
    pub fn from_value(v: &Value, file: &Path) -> Result<Team, TeamError> {
        let top = v
            .as_mapping()
            .ok_or_else(|| err(file, "a team description is a mapping"))?;
        for k in top.keys() {
            let k = k.as_str().unwrap_or("");
            if !["object", "robots", "arms"].contains(&k) {
                return Err(err(
                    file,
                    format!("unknown key '{k}' (object, robots, arms)"),
                ));
            }
        }
        let object_mass = top
            .get("object")
            .and_then(|o| o.get("mass"))
            .and_then(Value::as_f64)
            .filter(|m| m.is_finite() && *m >= 0.0)
            .ok_or_else(|| err(file, "object.mass: a mass >= 0 (kg) is needed"))?;
        let entries = |key: &str| -> Result<Vec<(String, Mapping)>, TeamError> {
            let m = top
                .get(key)
                .and_then(Value::as_mapping)
                .filter(|m| !m.is_empty())
                .ok_or_else(|| {
                    err(
                        file,
                        format!("{key}: a non-empty mapping of names is needed"),
                    )
                })?;
            m.iter()
                .map(|(k, v)| {
                    let name = k
                        .as_str()
                        .ok_or_else(|| err(file, format!("{key}: a name is not a string")))?;
                    let fields = v
                        .as_mapping()
                        .ok_or_else(|| err(file, format!("{key}.{name}: a mapping is needed")))?;
                    Ok((name.to_string(), fields.clone()))
                })
                .collect()
        };
        let text = |what: &str, m: &Mapping, key: &str| -> Result<String, TeamError> {
            m.get(key)
                .and_then(Value::as_str)
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .ok_or_else(|| err(file, format!("{what}.{key}: a non-empty string is needed")))
        };
        let mut robots = vec![];
        for (name, m) in entries("robots")? {
            let what = format!("robots.{name}");
            only_keys(file, &what, &m, &["platform", "urdf", "root_link"])?;
            robots.push(Robot {
                platform: text(&what, &m, "platform")?,
                urdf: text(&what, &m, "urdf")?,
                root_link: text(&what, &m, "root_link")?,
                name,
            });
        }
        let mut arms: Vec<Arm> = vec![];
        for (name, m) in entries("arms")? {
            let what = format!("arms.{name}");
            only_keys(
                file,
                &what,
                &m,
                &["robot", "side", "tip_link", "sensor_link", "grasp"],
            )?;
            let robot_name = text(&what, &m, "robot")?;
            let robot = robots
                .iter()
                .position(|r| r.name == robot_name)
                .ok_or_else(|| err(file, format!("{what}.robot: no robot '{robot_name}'")))?;
            let side = match text(&what, &m, "side")?.as_str() {
                "left" => Side::Left,
                "right" => Side::Right,
                s => return Err(err(file, format!("{what}.side: left or right, got '{s}'"))),
            };
            if let Some(other) = arms.iter().find(|a| a.robot == robot && a.side == side) {
                return Err(err(
                    file,
                    format!(
                        "{what}: {} already is the {:?} arm of {robot_name}",
                        other.name, side
                    ),
                ));
            }
            let grasp = m
                .get("grasp")
                .and_then(Value::as_mapping)
                .ok_or_else(|| err(file, format!("{what}.grasp: {{rho, eta}} is needed")))?;
            let rho = floats::<3>(file, &format!("{what}.grasp.rho"), grasp.get("rho"))?;
            let eta = floats::<4>(file, &format!("{what}.grasp.eta"), grasp.get("eta"))?;
            let norm = eta.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > 1e-2 {
                return Err(err(
                    file,
                    format!("{what}.grasp.eta: a unit quaternion (w, x, y, z) is needed, |eta| = {norm}"),
                ));
            }
            arms.push(Arm {
                tip_link: text(&what, &m, "tip_link")?,
                sensor_link: text(&what, &m, "sensor_link")?,
                name,
                robot,
                side,
                rho,
                eta,
            });
        }
        Ok(Team {
            robots,
            arms,
            object_mass,
        })
    }

    /// Every node's team parameters: the one rule of which node is told which team fact.
    pub fn facts(&self) -> Vec<NodeFacts> {
        use DefaultValue::{Double, DoubleArray, Int, String as Str, StringArray};
        let names =
            |f: &dyn Fn(&Arm) -> String| -> Vec<String> { self.arms.iter().map(f).collect() };
        let arm_names = names(&|a: &Arm| a.name.clone());
        let platforms: Vec<String> = self.robots.iter().map(|r| r.platform.clone()).collect();
        let robots: Vec<String> = self.robots.iter().map(|r| r.name.clone()).collect();
        let rho: Vec<f64> = self.arms.iter().flat_map(|a| a.rho).collect();
        let eta: Vec<f64> = self.arms.iter().flat_map(|a| a.eta).collect();
        let p = |name: &str, v: DefaultValue| (name.to_string(), v);
        let mut out = vec![NodeFacts {
            node: "/sim_bridge".into(),
            params: vec![
                p("team.arms", StringArray(arm_names.clone())),
                p("team.platforms", StringArray(platforms.clone())),
                p("team.robots", StringArray(robots)),
            ],
        }];
        for (i, a) in self.arms.iter().enumerate() {
            let r = &self.robots[a.robot];
            out.push(NodeFacts {
                node: format!("/{}/arm", a.name),
                params: vec![
                    p("arm_id", Int(i as i64 + 1)),
                    p("platform", Str(r.platform.clone())),
                    p("urdf", Str(r.urdf.clone())),
                    p("root_link", Str(r.root_link.clone())),
                    p("tip_link", Str(a.tip_link.clone())),
                    p("sensor_link", Str(a.sensor_link.clone())),
                    p("grasp.rho", DoubleArray(a.rho.to_vec())),
                    p("grasp.eta", DoubleArray(a.eta.to_vec())),
                    p("n_arms", Int(self.arms.len() as i64)),
                    p("object.mass", Double(self.object_mass)),
                ],
            });
        }
        for (k, r) in self.robots.iter().enumerate() {
            let mut mine: Vec<&Arm> = self.arms.iter().filter(|a| a.robot == k).collect();
            mine.sort_by_key(|a| a.side != Side::Left);
            out.push(NodeFacts {
                node: format!("/{}/base_coordinator", r.platform),
                params: vec![
                    p("platform", Str(r.platform.clone())),
                    p(
                        "arms",
                        StringArray(mine.iter().map(|a| a.name.clone()).collect()),
                    ),
                ],
            });
        }
        out.push(NodeFacts {
            node: "/object_trajectory".into(),
            params: vec![p("arms", StringArray(arm_names.clone()))],
        });
        out.push(NodeFacts {
            node: "/internal_wrench".into(),
            params: vec![
                p("arms", StringArray(arm_names.clone())),
                p("grasp.rho", DoubleArray(rho)),
                p("grasp.eta", DoubleArray(eta)),
                p(
                    "urdfs",
                    StringArray(names(&|a: &Arm| self.robots[a.robot].urdf.clone())),
                ),
                p(
                    "root_links",
                    StringArray(names(&|a: &Arm| self.robots[a.robot].root_link.clone())),
                ),
                p(
                    "tip_links",
                    StringArray(names(&|a: &Arm| a.tip_link.clone())),
                ),
                p(
                    "sensor_links",
                    StringArray(names(&|a: &Arm| a.sensor_link.clone())),
                ),
            ],
        });
        out.push(NodeFacts {
            node: "/supervisor".into(),
            params: vec![
                p("team.arms", StringArray(arm_names)),
                p("team.platforms", StringArray(platforms)),
            ],
        });
        out
    }
}

fn only_keys(file: &Path, what: &str, m: &Mapping, keys: &[&str]) -> Result<(), TeamError> {
    for k in m.keys() {
        let k = k.as_str().unwrap_or("");
        if !keys.contains(&k) {
            return Err(err(
                file,
                format!("{what}: unknown key '{k}' ({})", keys.join(", ")),
            ));
        }
    }
    Ok(())
}

fn floats<const N: usize>(
    file: &Path,
    what: &str,
    v: Option<&Value>,
) -> Result<[f64; N], TeamError> {
    let bad = || err(file, format!("{what}: {N} finite numbers are needed"));
    let s = v.and_then(Value::as_sequence).ok_or_else(bad)?;
    if s.len() != N {
        return Err(bad());
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(s) {
        *o = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
    }
    Ok(out)
}

/// Deep merge: `over`'s entries replace `base`'s, mappings merged key by key (order: `base`'s, then new keys).
fn merge(base: &mut Value, over: &Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(bv) => merge(bv, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

/// Resolves `extends:` in `v` (read from `file`): the named description with `v`'s other entries over it.
pub(crate) fn resolve(v: Value, file: &Path, depth: usize) -> Result<Value, TeamError> {
    let Value::Mapping(mut m) = v else {
        return Ok(v);
    };
    let Some(base) = m.remove("extends") else {
        return Ok(Value::Mapping(m));
    };
    let base = base
        .as_str()
        .ok_or_else(|| err(file, "extends: a file name is needed"))?;
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut out = load_resolved(&dir.join(base), depth + 1)?;
    merge(&mut out, &Value::Mapping(m));
    Ok(out)
}

pub(crate) fn load_resolved(path: &Path, depth: usize) -> Result<Value, TeamError> {
    if depth > 8 {
        return Err(err(path, "extends: more than 8 levels (a cycle?)"));
    }
    let text = std::fs::read_to_string(path).map_err(|e| err(path, format!("cannot read: {e}")))?;
    let v: Value = serde_yaml::from_str(&text).map_err(|e| err(path, format!("YAML: {e}")))?;
    resolve(v, path, depth)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) const TEAM: &str = "object: {mass: 3.2}\n\
        robots:\n  robot1: {platform: platform1, urdf: urdf/robot1.urdf, root_link: base_link}\n\
        arms:\n  \
          arm1: {robot: robot1, side: right, tip_link: r_ee, sensor_link: r_ft, grasp: {rho: [0.0, -0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}}\n  \
          arm2: {robot: robot1, side: left, tip_link: l_ee, sensor_link: l_ft, grasp: {rho: [0.0, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}}\n";

    pub(super) fn team() -> Team {
        Team::from_value(&serde_yaml::from_str(TEAM).unwrap(), Path::new("t.yaml")).unwrap()
    }

    #[test]
    fn every_node_is_told_its_facts_in_arm_id_order_and_the_coordinator_left_first() {
        let f = team().facts();
        let get = |node: &str, name: &str| {
            f.iter()
                .find(|n| n.node == node)
                .and_then(|n| n.params.iter().find(|(k, _)| k == name))
                .map(|(_, v)| v.clone())
                .unwrap()
        };
        assert_eq!(get("/arm2/arm", "arm_id"), DefaultValue::Int(2));
        assert_eq!(get("/arm1/arm", "n_arms"), DefaultValue::Int(2));
        assert_eq!(
            get("/platform1/base_coordinator", "arms"),
            DefaultValue::StringArray(vec!["arm2".into(), "arm1".into()])
        );
        assert_eq!(
            get("/internal_wrench", "grasp.rho"),
            DefaultValue::DoubleArray(vec![0.0, -0.28, 0.0, 0.0, 0.28, 0.0])
        );
        assert_eq!(
            get("/sim_bridge", "team.robots"),
            DefaultValue::StringArray(vec!["robot1".into()])
        );
    }

    #[test]
    fn bad_descriptions_are_refused_with_the_reason() {
        let bad = |s: &str| {
            Team::from_value(&serde_yaml::from_str(s).unwrap(), Path::new("t.yaml"))
                .unwrap_err()
                .to_string()
        };
        assert!(
            bad(&TEAM.replace("side: left", "side: right")).contains("already is the Right arm")
        );
        assert!(
            bad(&TEAM.replace("robot: robot1, side: left", "robot: robot9, side: left"))
                .contains("arms.arm2.robot: no robot 'robot9'")
        );
        assert!(bad(&TEAM.replace(
            "[1.0, 0.0, 0.0, 0.0]}}\n  arm2",
            "[2.0, 0.0, 0.0, 0.0]}}\n  arm2"
        ))
        .contains("arms.arm1.grasp.eta: a unit quaternion"));
        assert!(bad(&TEAM.replace("mass: 3.2", "mass: -1.0")).contains("object.mass"));
    }
}

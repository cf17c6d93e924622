//! What a scenario run recorded: the scenario topics of its bag (folder or `.mcap` file), sim time
//! in s.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use coop_graph::topics;
use coop_msgs::geometry_msgs::{Pose, PoseStamped};
use coop_msgs::msg::{GraspEstimate, InternalWrenchArray};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::error::{ferr, ScenarioError};

/// Seconds of a header stamp.
fn secs(t: &coop_msgs::builtin_interfaces::Time) -> f64 {
    t.sec as f64 + t.nanosec as f64 * 1e-9
}

/// Pose message to isometry (a zero quaternion is the identity).
fn iso(p: &Pose) -> Isometry3<f64> {
    let q = Quaternion::new(
        p.orientation.w,
        p.orientation.x,
        p.orientation.y,
        p.orientation.z,
    );
    let r = if q.norm() > 0.0 {
        UnitQuaternion::from_quaternion(q)
    } else {
        UnitQuaternion::identity()
    };
    Isometry3::from_parts(
        Translation3::new(p.position.x, p.position.y, p.position.z),
        r,
    )
}

/// One grasp estimate sample.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    pub t: f64,
    pub rho: Vector3<f64>,
    pub eta: UnitQuaternion<f64>,
    pub converged: bool,
}

/// One arm's internal-wrench samples: (t, f_int force, measured force), object axes.
pub type ArmSamples = Vec<(f64, Vector3<f64>, Vector3<f64>)>;

/// What a scenario run recorded (sim time in s).
#[derive(Debug, Clone, Default)]
pub struct Run {
    /// Per arm (arm_id order): (t, f_int force, measured force), object axes.
    pub internal: Vec<ArmSamples>,
    pub object_pose: Vec<(f64, Isometry3<f64>)>,
    pub desired_pose: Vec<(f64, Isometry3<f64>)>,
    /// The sim bridge's own object trace (`logs/object_trace.csv`, every 10th step, complete), if read:
    /// the push deflections use it instead of the best-effort recorded `/object/pose`, whose gaps
    /// (20 % of the samples lost in one loaded CI run) moved a window mean by 15 %.
    pub object_trace: Vec<(f64, Isometry3<f64>)>,
    /// By arm name.
    pub estimates: BTreeMap<String, Vec<Estimate>>,
}

/// The `.mcap` files of a bag folder in name order, or the file itself.
fn mcap_files(path: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| ferr(path, format!("cannot read the bag folder: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(ferr(path, "no .mcap file in the bag folder"));
    }
    Ok(v)
}

impl Run {
    /// Reads the scenario topics of a bag (folder or .mcap file).
    pub fn read(path: &Path) -> Result<Run, ScenarioError> {
        let mut run = Run::default();
        for file in mcap_files(path)? {
            let bytes = std::fs::read(&file).map_err(|e| ferr(&file, e))?;
            let stream = mcap::MessageStream::new(&bytes).map_err(|e| ferr(&file, e))?;
            for m in stream {
                let Ok(m) = m else { break }; // a truncated tail: keep what was read
                let topic = m.channel.topic.as_str();
                let bad = |e: coop_msgs::CdrError| ferr(&file, format!("{topic}: {e}"));
                if topic == topics::OBJECT_INTERNAL_WRENCH {
                    let a: InternalWrenchArray = coop_msgs::from_cdr(&m.data).map_err(bad)?;
                    let t = secs(&a.header.stamp);
                    if run.internal.len() < a.arms.len() {
                        run.internal.resize(a.arms.len(), vec![]);
                    }
                    for (j, w) in a.arms.iter().enumerate() {
                        let f = &w.internal.force;
                        let h = &w.measured.force;
                        run.internal[j].push((
                            t,
                            Vector3::new(f.x, f.y, f.z),
                            Vector3::new(h.x, h.y, h.z),
                        ));
                    }
                } else if topic == topics::OBJECT_POSE || topic == topics::OBJECT_DESIRED_POSE {
                    let p: PoseStamped = coop_msgs::from_cdr(&m.data).map_err(bad)?;
                    let s = (secs(&p.header.stamp), iso(&p.pose));
                    if topic == topics::OBJECT_POSE {
                        run.object_pose.push(s);
                    } else {
                        run.desired_pose.push(s);
                    }
                } else if topic.ends_with("/grasp_estimate") {
                    let g: GraspEstimate = coop_msgs::from_cdr(&m.data).map_err(bad)?;
                    let q = Quaternion::new(g.eta.w, g.eta.x, g.eta.y, g.eta.z);
                    run.estimates
                        .entry(g.arm_name.clone())
                        .or_default()
                        .push(Estimate {
                            t: secs(&g.header.stamp),
                            rho: Vector3::new(g.rho.x, g.rho.y, g.rho.z),
                            eta: UnitQuaternion::from_quaternion(q),
                            converged: g.converged,
                        });
                }
            }
        }
        for v in &mut run.internal {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v.dedup_by(|a, b| a.0 == b.0);
        }
        for v in [&mut run.object_pose, &mut run.desired_pose] {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v.dedup_by(|a, b| a.0 == b.0);
        }
        for v in run.estimates.values_mut() {
            v.sort_by(|a, b| a.t.total_cmp(&b.t));
        }
        if run.internal.is_empty() {
            return Err(ferr(
                path,
                format!(
                    "no {} in the bag (was internal_wrench_node running and recorded?)",
                    topics::OBJECT_INTERNAL_WRENCH
                ),
            ));
        }
        Ok(run)
    }
}

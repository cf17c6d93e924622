//! # coop_scenarios: the issue 9 scenarios' numbers, from the recorded bag
//!
//! A scenario run is the real node suite (team.sh) recorded by recorder_node. [`Run::read`] takes from
//! the bag `/object/internal_wrench` (f_int per arm (24), computed by internal_wrench_node with the TRUE
//! grasps, so it is the stress the object really feels), `/object/pose` vs `/object/desired_pose` (path
//! error) and `/{arm}/grasp_estimate` (the online estimates); [`summarize`] turns them into the numbers
//! issue 9 asks for; [`report`] puts the off/on variants of each scenario beside the targets.
//! Internal forces are smoothed by the paper's 300 ms moving average before peaks and deviations.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use coop_msgs::geometry_msgs::{Pose, PoseStamped};
use coop_msgs::msg::{GraspEstimate, InternalWrenchArray};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub mod figures;

/// Errors name the file and the reason.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{}: {reason}", path.display())]
    File { path: PathBuf, reason: String },
    #[error("{0}")]
    Usage(String),
}

fn ferr(path: &Path, reason: impl ToString) -> ScenarioError {
    ScenarioError::File {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Seconds of a header stamp.
fn secs(t: &coop_msgs::builtin_interfaces::Time) -> f64 {
    t.sec as f64 + t.nanosec as f64 * 1e-9
}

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
                if topic == "/object/internal_wrench" {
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
                } else if topic == "/object/pose" || topic == "/object/desired_pose" {
                    let p: PoseStamped = coop_msgs::from_cdr(&m.data).map_err(bad)?;
                    let s = (secs(&p.header.stamp), iso(&p.pose));
                    if topic == "/object/pose" {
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
            return Err(ferr(path, "no /object/internal_wrench in the bag (was internal_wrench_node running and recorded?)"));
        }
        Ok(run)
    }
}

/// Trailing moving average over `window` seconds of uniformly sampled vectors.
pub fn moving_average(t: &[f64], x: &[Vector3<f64>], window: f64) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(x.len());
    let mut sum = Vector3::zeros();
    let mut start = 0;
    for i in 0..x.len() {
        sum += x[i];
        while t[i] - t[start] >= window - 1e-9 && start < i {
            sum -= x[start];
            start += 1;
        }
        out.push(sum / (i + 1 - start) as f64);
    }
    out
}

/// Standard deviation of a vector signal: `sqrt(sum over axes of the variance)`.
pub fn vector_std(x: &[Vector3<f64>]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let n = x.len() as f64;
    let mean: Vector3<f64> = x.iter().sum::<Vector3<f64>>() / n;
    (x.iter().map(|v| (v - mean).norm_squared()).sum::<f64>() / n).sqrt()
}

/// First time after which `err(t) <= bound` holds until the end (None if it never settles).
pub fn settling_time(samples: &[(f64, f64)], bound: f64) -> Option<f64> {
    let mut t_in = None;
    for &(t, e) in samples {
        if e <= bound {
            if t_in.is_none() {
                t_in = Some(t);
            }
        } else {
            t_in = None;
        }
    }
    t_in
}

/// Per-arm internal force statistics (smoothed by 300 ms).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ArmForces {
    /// Peak of the smoothed `|f_int|` (N) and its time (s from the run's start).
    pub peak: f64,
    pub peak_time: f64,
    /// Standard deviation of the smoothed `f_int` vector (N).
    pub std: f64,
    /// Mean of the measured force (object axes) over the last second (N): the arm's share of the load.
    pub measured_end: [f64; 3],
    /// Smoothed `|f_int|` at the end (N).
    pub end: f64,
    /// Smoothed `|f_int|` (t, N), decimated to ~1 per 0.1 s (for the figures).
    #[serde(default)]
    pub series: Vec<(f64, f64)>,
}

/// The numbers of one scenario run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct Summary {
    pub scenario: String,
    pub variant: String,
    pub duration: f64,
    pub arms: Vec<ArmForces>,
    /// Peak smoothed `|f_int|` over all arms (N).
    pub peak_internal_force: f64,
    /// Peak smoothed `|f_int|` within the first 10 s (N).
    pub peak_internal_force_10s: f64,
    /// Object position error vs the desired pose: max and RMS (m).
    pub path_error_max: f64,
    pub path_error_rms: f64,
    /// Per estimated arm: final orientation error (deg) / grasp-point error (m) vs the true grasp, the
    /// time after which they stay within 0.5 deg / 1 cm, the first time the estimator said converged.
    pub estimates: BTreeMap<String, EstimateSummary>,
    /// Push scenario: mean object displacement during the force push (m, +x) and the torque push (rad,
    /// about z), relative to the mean pose just before the first push.
    pub push_deflection_x: Option<f64>,
    pub push_deflection_yaw: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct EstimateSummary {
    pub angle_error_start_deg: f64,
    pub angle_error_end_deg: f64,
    pub angle_settle_time: Option<f64>,
    pub rho_error_start: f64,
    pub rho_error_end: f64,
    pub rho_settle_time: Option<f64>,
    pub converged_time: Option<f64>,
    /// Error samples (t, deg, m), decimated to ~1 per 0.1 s (for plots/tables).
    pub series: Vec<(f64, f64, f64)>,
}

/// The true grasp of each arm (for the estimate errors): `(rho, eta)` by arm name.
pub type TrueGrasps = BTreeMap<String, (Vector3<f64>, UnitQuaternion<f64>)>;

/// Reads the true grasps from a coop_world WorldConfig YAML (`arms[].name`, `arms[].grasp.rho/eta` w x y z).
pub fn true_grasps(world_file: &Path) -> Result<TrueGrasps, ScenarioError> {
    let text = std::fs::read_to_string(world_file).map_err(|e| ferr(world_file, e))?;
    let v: serde_yaml::Value = serde_yaml::from_str(&text).map_err(|e| ferr(world_file, e))?;
    let mut out = TrueGrasps::new();
    let arms = v
        .get("arms")
        .and_then(|a| a.as_sequence())
        .ok_or_else(|| ferr(world_file, "no arms list"))?;
    for (i, a) in arms.iter().enumerate() {
        let name = a
            .get("name")
            .and_then(|n| n.as_str())
            .ok_or_else(|| ferr(world_file, format!("arms[{i}]: no name")))?;
        let nums = |k: &str, n: usize| -> Result<Vec<f64>, ScenarioError> {
            let s = a
                .get("grasp")
                .and_then(|g| g.get(k))
                .and_then(|x| x.as_sequence());
            let v: Vec<f64> = s
                .map(|s| s.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default();
            if v.len() != n {
                return Err(ferr(
                    world_file,
                    format!("arms[{i}].grasp.{k} needs {n} numbers"),
                ));
            }
            Ok(v)
        };
        let r = nums("rho", 3)?;
        let e = nums("eta", 4)?;
        out.insert(
            name.to_string(),
            (
                Vector3::new(r[0], r[1], r[2]),
                UnitQuaternion::from_quaternion(Quaternion::new(e[0], e[1], e[2], e[3])),
            ),
        );
    }
    Ok(out)
}

/// Reads the sim bridge's object trace CSV (header with `t,x,y,z,qw,qx,qy,qz` among its columns):
/// `(t, object pose)`, sim time from step 0. A bad line is an error naming the file and the line.
pub fn read_object_trace(path: &Path) -> Result<Vec<(f64, Isometry3<f64>)>, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|e| ferr(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| ferr(path, "empty trace"))?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h.trim() == n)
            .ok_or_else(|| ferr(path, format!("no column '{n}' in the header")))
    };
    let idx = [
        col("t")?,
        col("x")?,
        col("y")?,
        col("z")?,
        col("qw")?,
        col("qx")?,
        col("qy")?,
        col("qz")?,
    ];
    let mut out = vec![];
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let mut v = [0.0; 8];
        for (k, &c) in idx.iter().enumerate() {
            v[k] = f
                .get(c)
                .and_then(|x| x.trim().parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| ferr(path, format!("line {}: column {c} is not a number", i + 2)))?;
        }
        let q = UnitQuaternion::from_quaternion(Quaternion::new(v[4], v[5], v[6], v[7]));
        out.push((
            v[0],
            Isometry3::from_parts(Translation3::new(v[1], v[2], v[3]), q),
        ));
    }
    Ok(out)
}

fn window_mean<T: Copy>(s: &[(f64, T)], a: f64, b: f64, f: impl Fn(T) -> f64) -> Option<f64> {
    let v: Vec<f64> = s
        .iter()
        .filter(|(t, _)| *t >= a && *t <= b)
        .map(|(_, x)| f(*x))
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The numbers of one run. `push_windows`: (before, force push plateau, torque push plateau) as (a, b)
/// in s from the run's start, for the push scenario.
pub fn summarize(
    run: &Run,
    scenario: &str,
    variant: &str,
    truth: &TrueGrasps,
    push_windows: Option<[(f64, f64); 3]>,
) -> Summary {
    // times are sim time from step 0 (the stamps), so the push windows (world time) and settling
    // times do not depend on when the recorder caught the first sample
    let t0 = 0.0;
    let mut s = Summary {
        scenario: scenario.into(),
        variant: variant.into(),
        ..Default::default()
    };
    for arm in &run.internal {
        let t: Vec<f64> = arm.iter().map(|x| x.0 - t0).collect();
        let f: Vec<Vector3<f64>> = arm.iter().map(|x| x.1).collect();
        let sm = moving_average(&t, &f, 0.3);
        let (mut peak, mut peak_t) = (0.0, 0.0);
        for (ti, v) in t.iter().zip(&sm) {
            if v.norm() > peak {
                peak = v.norm();
                peak_t = *ti;
            }
            if *ti <= 10.0 {
                s.peak_internal_force_10s = s.peak_internal_force_10s.max(v.norm());
            }
        }
        let tend = t.last().copied().unwrap_or(0.0);
        let last: Vec<Vector3<f64>> = arm
            .iter()
            .zip(&t)
            .filter(|(_, ti)| **ti >= tend - 1.0)
            .map(|(x, _)| x.2)
            .collect();
        let m = last.iter().sum::<Vector3<f64>>() / last.len().max(1) as f64;
        s.duration = s.duration.max(tend);
        s.peak_internal_force = s.peak_internal_force.max(peak);
        let mut series = vec![];
        let mut next = f64::NEG_INFINITY;
        for (ti, v) in t.iter().zip(&sm) {
            if *ti >= next {
                series.push((*ti, v.norm()));
                next = ti + 0.1;
            }
        }
        s.arms.push(ArmForces {
            peak,
            peak_time: peak_t,
            std: vector_std(&sm),
            measured_end: [m.x, m.y, m.z],
            end: sm.last().map_or(0.0, |v| v.norm()),
            series,
        });
    }
    // path error at the stamps both poses have
    let desired: BTreeMap<i64, Isometry3<f64>> = run
        .desired_pose
        .iter()
        .map(|(t, p)| ((t * 1e6).round() as i64, *p))
        .collect();
    let mut sq = 0.0;
    let mut n = 0usize;
    for (t, p) in &run.object_pose {
        if let Some(d) = desired.get(&((t * 1e6).round() as i64)) {
            let e = (p.translation.vector - d.translation.vector).norm();
            s.path_error_max = s.path_error_max.max(e);
            sq += e * e;
            n += 1;
        }
    }
    s.path_error_rms = if n > 0 { (sq / n as f64).sqrt() } else { 0.0 };
    for (name, est) in &run.estimates {
        let Some((rho, eta)) = truth.get(name) else {
            continue;
        };
        let err: Vec<(f64, f64, f64)> = est
            .iter()
            .map(|e| {
                (
                    e.t - t0,
                    e.eta.angle_to(eta).to_degrees(),
                    (e.rho - rho).norm(),
                )
            })
            .collect();
        let a: Vec<(f64, f64)> = err.iter().map(|x| (x.0, x.1)).collect();
        let r: Vec<(f64, f64)> = err.iter().map(|x| (x.0, x.2)).collect();
        let mut series = vec![];
        let mut next = f64::NEG_INFINITY;
        for x in &err {
            if x.0 >= next {
                series.push(*x);
                next = x.0 + 0.1;
            }
        }
        s.estimates.insert(
            name.clone(),
            EstimateSummary {
                angle_error_start_deg: err.first().map_or(0.0, |x| x.1),
                angle_error_end_deg: err.last().map_or(0.0, |x| x.1),
                angle_settle_time: settling_time(&a, 0.5),
                rho_error_start: err.first().map_or(0.0, |x| x.2),
                rho_error_end: err.last().map_or(0.0, |x| x.2),
                rho_settle_time: settling_time(&r, 0.01),
                converged_time: est.iter().find(|e| e.converged).map(|e| e.t - t0),
                series,
            },
        );
    }
    if let Some([before, fw, tw]) = push_windows {
        let src = if run.object_trace.is_empty() {
            &run.object_pose
        } else {
            &run.object_trace
        };
        let p: Vec<(f64, Isometry3<f64>)> = src.iter().map(|(t, p)| (t - t0, *p)).collect();
        let x0 = window_mean(&p, before.0, before.1, |q| q.translation.x);
        let y0 = window_mean(&p, before.0, before.1, |q| q.rotation.euler_angles().2);
        let x1 = window_mean(&p, fw.0, fw.1, |q| q.translation.x);
        let y1 = window_mean(&p, tw.0, tw.1, |q| q.rotation.euler_angles().2);
        s.push_deflection_x = x0.zip(x1).map(|(a, b)| b - a);
        s.push_deflection_yaw = y0.zip(y1).map(|(a, b)| b - a);
    }
    s
}

/// Pushes of params/world_push.yaml: 20 N along +x, 30 N m about z.
pub const PUSH_FORCE: f64 = 20.0;
pub const PUSH_TORQUE: f64 = 30.0;
/// Requested object stiffness of the impedance scenario (nodes/scenarios/gen_params.py `OBJECT_K`):
/// translational `K_o,tt` [N/m] and rotational about z [N m/rad].
pub const IMPEDANCE_SCENARIO_K_T: f64 = 1600.0;
pub const IMPEDANCE_SCENARIO_K_RZ: f64 = 400.0;

/// One line of the report: a quantity, the target, off, on, verdict.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Line {
    pub scenario: String,
    pub quantity: String,
    pub target: String,
    pub off: Option<f64>,
    pub on: Option<f64>,
    pub unit: String,
    pub met: Option<bool>,
}

fn line(
    sc: &str,
    q: &str,
    target: &str,
    off: Option<f64>,
    on: Option<f64>,
    unit: &str,
    met: Option<bool>,
) -> Line {
    Line {
        scenario: sc.into(),
        quantity: q.into(),
        target: target.into(),
        off,
        on,
        unit: unit.into(),
        met,
    }
}

/// The report lines of a scenario from its off/on summaries (either may be missing).
pub fn report_lines(off: Option<&Summary>, on: Option<&Summary>) -> Vec<Line> {
    let sc = off.or(on).map(|s| s.scenario.clone()).unwrap_or_default();
    let g = |s: Option<&Summary>, f: &dyn Fn(&Summary) -> Option<f64>| s.and_then(f);
    let est = |s: &Summary, arm: &str| s.estimates.get(arm).cloned();
    let arm4 = "arm4";
    let mut v = vec![];
    match sc.as_str() {
        "transport" => {
            let p10 = |s: &Summary| Some(s.peak_internal_force_10s);
            v.push(line(
                &sc,
                "peak |f_int| in the first 10 s (smoothed)",
                "off: tens of N",
                g(off, &p10),
                g(on, &p10),
                "N",
                g(off, &p10).map(|x| x >= 10.0),
            ));
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int| (smoothed, all arms, whole run)",
                "on: < 10 N",
                g(off, &pk),
                g(on, &pk),
                "N",
                g(on, &pk).map(|x| x < 10.0),
            ));
            let a_end = |s: &Summary| est(s, arm4).map(|e| e.angle_error_end_deg);
            v.push(line(
                &sc,
                "arm 4 bias estimate error at the end",
                "on: < 0.5 deg",
                None,
                g(on, &a_end),
                "deg",
                g(on, &a_end).map(|x| x < 0.5),
            ));
            let a_t = |s: &Summary| est(s, arm4).and_then(|e| e.angle_settle_time);
            v.push(line(
                &sc,
                "time after which the arm 4 estimate stays within 0.5 deg",
                "on: < 10 s",
                None,
                g(on, &a_t),
                "s",
                Some(g(on, &a_t).is_some_and(|x| x < 10.0)),
            ));
            let pe = |s: &Summary| Some(s.path_error_max);
            v.push(line(
                &sc,
                "object path error (max)",
                "on: < 3 cm",
                g(off, &pe),
                g(on, &pe),
                "m",
                g(on, &pe).map(|x| x < 0.03),
            ));
        }
        "arc" => {
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int| (smoothed)",
                "on: bounded (below off)",
                g(off, &pk),
                g(on, &pk),
                "N",
                g(off, &pk).zip(g(on, &pk)).map(|(a, b)| b < a),
            ));
            let r_end = |s: &Summary| est(s, arm4).map(|e| e.rho_error_end);
            v.push(line(
                &sc,
                "arm 4 grasp-point error at the end",
                "on: < 1 cm",
                None,
                g(on, &r_end),
                "m",
                g(on, &r_end).map(|x| x < 0.01),
            ));
            let r_t = |s: &Summary| est(s, arm4).and_then(|e| e.rho_settle_time);
            v.push(line(
                &sc,
                "time after which it stays under 1 cm",
                "-",
                None,
                g(on, &r_t),
                "s",
                None,
            ));
        }
        "push" => {
            let dx = |s: &Summary| s.push_deflection_x;
            let dy = |s: &Summary| s.push_deflection_yaw;
            let same = |f: &dyn Fn(&Summary) -> Option<f64>| {
                g(off, f)
                    .zip(g(on, f))
                    .map(|(a, b)| (a - b).abs() <= 0.05 * a.abs().max(1e-9))
            };
            v.push(line(
                &sc,
                "deflection under the 20 N push (x)",
                "on = off (within 5 %)",
                g(off, &dx),
                g(on, &dx),
                "m",
                same(&dx),
            ));
            v.push(line(
                &sc,
                "deflection under the 30 N m push (yaw)",
                "on = off (within 5 %)",
                g(off, &dy),
                g(on, &dy),
                "rad",
                same(&dy),
            ));
        }
        "impedance" => {
            // on: every arm's impedance from the requested object impedance (gen_params.py OBJECT_K): the
            // plateau deflection is the push over the requested object stiffness; off: the paper's arms
            // (K_o = 800 N/m, 216.08 N m/rad about z: slower, not settled inside the windows)
            let dx = |s: &Summary| s.push_deflection_x;
            let dy = |s: &Summary| s.push_deflection_yaw;
            for (q, f, want, unit) in [
                (
                    "deflection under the 20 N push (x)",
                    &dx as &dyn Fn(&Summary) -> Option<f64>,
                    PUSH_FORCE / IMPEDANCE_SCENARIO_K_T,
                    "m",
                ),
                (
                    "deflection under the 30 N m push (yaw)",
                    &dy,
                    PUSH_TORQUE / IMPEDANCE_SCENARIO_K_RZ,
                    "rad",
                ),
            ] {
                v.push(line(
                    &sc,
                    q,
                    &format!("on = push / requested K_o = {want:.4} {unit} (within 10 %)"),
                    g(off, f),
                    g(on, f),
                    unit,
                    g(on, f).map(|b| (b - want).abs() <= 0.1 * want),
                ));
            }
        }
        "load" => {
            for (i, want) in [30.0, 20.0, 20.0, 30.0].iter().enumerate() {
                let f = move |s: &Summary| s.arms.get(i).map(|a| -a.measured_end[2]);
                // on (shares + feedback to the distribution's internal part): within 1 N; off (the
                // shares in the gravity compensation only, the paper's kinematic errors uncorrected):
                // within 2.5 N, as tests/tests/integration/scenarios.rs
                let ok = |x: f64, tol: f64| (x - want).abs() <= tol;
                v.push(line(
                    &sc,
                    &format!("arm {} vertical load (last 1 s)", i + 1),
                    &format!("{want} N (on: within 1 N; off: within 2.5 N)"),
                    g(off, &f),
                    g(on, &f),
                    "N",
                    g(off, &f)
                        .zip(g(on, &f))
                        .map(|(a, b)| ok(a, 2.5) && ok(b, 1.0)),
                ));
            }
        }
        "eight" => {
            let s4 = |s: &Summary| s.arms.get(3).map(|a| a.std);
            let red = g(off, &s4).zip(g(on, &s4)).map(|(a, b)| b <= 0.2 * a);
            v.push(line(
                &sc,
                "sigma(f4) (smoothed, vector)",
                "on at least 80 % below off",
                g(off, &s4),
                g(on, &s4),
                "N",
                red,
            ));
            let pk = |s: &Summary| Some(s.peak_internal_force);
            v.push(line(
                &sc,
                "peak |f_int|",
                "-",
                g(off, &pk),
                g(on, &pk),
                "N",
                None,
            ));
        }
        _ => {}
    }
    v
}

/// Markdown table of report lines.
pub fn markdown(lines: &[Line]) -> String {
    let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4}"));
    let mut s = String::from("| scenario | quantity | issue target | off | on | unit | met |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for l in lines {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            l.scenario,
            l.quantity,
            l.target,
            f(l.off),
            f(l.on),
            l.unit,
            l.met.map_or("-", |m| if m { "yes" } else { "NO" })
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_and_std_on_closed_forms() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.001).collect();
        let x: Vec<Vector3<f64>> = t.iter().map(|_| Vector3::new(1.0, 2.0, 0.0)).collect();
        let m = moving_average(&t, &x, 0.3);
        assert!((m[999] - Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-12);
        // a ramp's trailing 300 ms average lags by 150 ms (window of 300 samples: 0.1495 s)
        let r: Vec<Vector3<f64>> = t.iter().map(|ti| Vector3::new(*ti, 0.0, 0.0)).collect();
        let m = moving_average(&t, &r, 0.3);
        assert!((m[999].x - (0.999 - 0.1495)).abs() < 1e-9, "{}", m[999].x);
        // +-1 square wave on one axis: std 1
        let sq: Vec<Vector3<f64>> = (0..1000)
            .map(|k| Vector3::new(if k % 2 == 0 { 1.0 } else { -1.0 }, 5.0, 0.0))
            .collect();
        assert!((vector_std(&sq) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn settling_time_is_the_last_entry_into_the_band() {
        let s = [(0.0, 5.0), (1.0, 0.4), (2.0, 0.6), (3.0, 0.3), (4.0, 0.2)];
        assert_eq!(settling_time(&s, 0.5), Some(3.0));
        assert_eq!(settling_time(&s[..3], 0.5), None);
    }

    #[test]
    fn report_verdicts_follow_the_targets() {
        let mut off = Summary {
            scenario: "eight".into(),
            variant: "off".into(),
            ..Default::default()
        };
        let arm = |std| ArmForces {
            peak: 1.0,
            peak_time: 0.0,
            std,
            measured_end: [0.0; 3],
            end: 0.0,
            series: vec![],
        };
        off.arms = vec![arm(1.0), arm(1.0), arm(1.0), arm(4.0)];
        let mut on = off.clone();
        on.variant = "on".into();
        on.arms[3].std = 0.5;
        let l = report_lines(Some(&off), Some(&on));
        assert_eq!(l[0].met, Some(true));
        on.arms[3].std = 1.0;
        assert_eq!(report_lines(Some(&off), Some(&on))[0].met, Some(false));
        assert!(markdown(&l).contains("| eight | sigma(f4)"));
    }

    #[test]
    fn the_object_trace_is_read_by_its_header_and_bad_lines_are_named() {
        let dir = std::env::temp_dir().join(format!("coop_scenarios_trace_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("object_trace.csv");
        let h = std::f64::consts::FRAC_1_SQRT_2;
        std::fs::write(
            &f,
            format!("step,t,x,y,z,qw,qx,qy,qz,platform1_x\n0,0e0,1.0,2.0,3.0,1.0,0.0,0.0,0.0,9\n10,1e-2,1.5,2.0,3.0,{h},0.0,0.0,{h},9\n"),
        )
        .unwrap();
        let tr = read_object_trace(&f).unwrap();
        assert_eq!(tr.len(), 2);
        assert!((tr[1].0 - 0.01).abs() < 1e-15 && (tr[1].1.translation.x - 1.5).abs() < 1e-15);
        assert!((tr[1].1.rotation.euler_angles().2 - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // the push windows use the trace when there is one (here: the only pose source)
        let run = Run {
            object_trace: (0..100)
                .map(|k| {
                    let t = k as f64 * 0.1;
                    let x = if t >= 2.0 { 0.0125 } else { 0.0 };
                    (t, Isometry3::translation(x, 0.0, 0.0))
                })
                .collect(),
            ..Default::default()
        };
        let truth = TrueGrasps::default();
        let s = summarize(
            &run,
            "push",
            "on",
            &truth,
            Some([(0.8, 1.1), (2.0, 3.4), (5.0, 6.7)]),
        );
        assert!((s.push_deflection_x.unwrap() - 0.0125).abs() < 1e-12);
        std::fs::write(&f, "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,nan\n").unwrap();
        let e = read_object_trace(&f).unwrap_err().to_string();
        assert!(
            e.contains("object_trace.csv") && e.contains("line 2"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

//! The analysis of one run: internal wrenches (24) per arm in the object frame, smoothed with the
//! 300 ms moving average, their statistics and peaks; object tracking error; end-effector paths
//! against the ideal path of (9); platform paths. Produces the [`RunReport`] (JSON) and the
//! [`RunSeries`] the plots draw.

use std::collections::BTreeMap;

use coop_control::grasp::{GraspDrift, GraspGeometry};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::errors::AnalysisError;
use crate::params::{OffsetSource, TeamParams};
use crate::recording::{lookup, Nanos, Recording};
use crate::schema::*;
use crate::stats::{mean_std, moving_average6, peaks, rms};
use coop_control::team::{internal_wrench, sensor_to_object};

/// Settings of one analysis.
#[derive(Debug, Clone)]
pub struct AnalysisConfig {
    pub run_name: String,
    /// Moving-average window (s), the paper's T_ma = 300 ms.
    pub moving_average_s: f64,
    /// Peak threshold (N); `None`: per arm mean + 2 std of the smoothed norm.
    pub peak_threshold: Option<f64>,
    pub peak_min_separation_s: f64,
    pub loop_deadband_m: f64,
    /// Statistics window (s from t_s); `None`: [0, end of the desired motion].
    pub window: Option<(f64, f64)>,
    /// Grasp geometry used in (24)-(25) and for the sensor -> object rotation: the controllers'
    /// estimates (the paper's choice) or, where known, the true grasps.
    pub use_true_grasp: bool,
    /// The deployment shape the run used (reported as given).
    pub deployment: Option<String>,
    /// The recorder's per-topic counts (its `summary_file`): the bag is checked against them.
    pub record_summary: Option<std::path::PathBuf>,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            run_name: "run".into(),
            moving_average_s: 0.3,
            peak_threshold: None,
            peak_min_separation_s: 2.0,
            loop_deadband_m: 0.02,
            window: None,
            use_true_grasp: false,
            deployment: None,
            record_summary: None,
        }
    }
}

/// Loop of the figure eight a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    Upper,
    Lower,
    Neither,
}

/// Time series of one arm for the plots.
#[derive(Debug, Clone, Default)]
pub struct ArmSeries {
    pub name: String,
    pub arm_id: u32,
    /// Seconds from t_s (all analysed steps, not only the window).
    pub t: Vec<f64>,
    pub internal_raw: Vec<Vector6<f64>>,
    pub internal: Vec<Vector6<f64>>,
    /// External part (26), before and after smoothing.
    pub external_raw: Vec<Vector6<f64>>,
    pub external: Vec<Vector6<f64>>,
    /// World positions: commanded x_i,d (9), reference x_i,r, actual x_i, ideal x*_i,d.
    pub commanded: Vec<(f64, Vector3<f64>)>,
    pub reference: Vec<(f64, Vector3<f64>)>,
    pub actual: Vec<(f64, Vector3<f64>)>,
    pub ideal: Vec<(f64, Vector3<f64>)>,
    /// Delta x_i of (9): commanded minus ideal, both integrated from the desired twist.
    pub drift: Vec<(f64, Vector3<f64>)>,
}

/// (t, x, y, yaw) of a platform.
pub type PlatformSample = (f64, f64, f64, f64);

/// Everything the plots need.
#[derive(Debug, Clone, Default)]
pub struct RunSeries {
    pub run_name: String,
    pub arms: Vec<ArmSeries>,
    /// (t, position) of the desired and actual object.
    pub object_desired: Vec<(f64, Vector3<f64>)>,
    pub object_actual: Vec<(f64, Vector3<f64>)>,
    pub tracking_error: Vec<(f64, f64)>,
    /// (t, x, y, yaw) per platform.
    pub platforms: Vec<(String, Vec<PlatformSample>)>,
    pub window: (f64, f64),
}

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

fn vec3_stats(t: &[f64], v: &[Vector3<f64>]) -> Vec3Stats {
    let comp = |k: usize| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
    let (mx, sx) = mean_std(&comp(0));
    let (my, sy) = mean_std(&comp(1));
    let (mz, sz) = mean_std(&comp(2));
    let norms: Vec<f64> = v.iter().map(|x| x.norm()).collect();
    let (mn, sn) = mean_std(&norms);
    let (imax, nmax) = norms
        .iter()
        .enumerate()
        .fold((0usize, f64::NAN), |acc, (i, &n)| {
            if acc.1.is_nan() || n > acc.1 {
                (i, n)
            } else {
                acc
            }
        });
    Vec3Stats {
        mean: [mx, my, mz],
        std: [sx, sy, sz],
        mean_norm: mn,
        std_norm: sn,
        std_vector: (sx * sx + sy * sy + sz * sz).sqrt(),
        rms_norm: rms(&norms),
        max_norm: nmax,
        t_max_norm: t.get(imax).copied().unwrap_or(f64::NAN),
    }
}

fn loop_means(v: &[Vector3<f64>], loops: &[Loop]) -> LoopMeans {
    let mut s = [Vector3::zeros(), Vector3::zeros()];
    let mut n = [0usize, 0usize];
    for (x, l) in v.iter().zip(loops) {
        match l {
            Loop::Upper => {
                s[0] += x;
                n[0] += 1
            }
            Loop::Lower => {
                s[1] += x;
                n[1] += 1
            }
            Loop::Neither => {}
        }
    }
    let m = |k: usize| {
        if n[k] == 0 {
            [f64::NAN; 3]
        } else {
            arr3(&(s[k] / n[k] as f64))
        }
    };
    LoopMeans {
        upper: m(0),
        upper_samples: n[0],
        lower: m(1),
        lower_samples: n[1],
    }
}

fn lin(w: &Vector6<f64>) -> Vector3<f64> {
    w.fixed_rows::<3>(0).into_owned()
}
fn ang(w: &Vector6<f64>) -> Vector3<f64> {
    w.fixed_rows::<3>(3).into_owned()
}

/// Sign changes of `v` (times of the first sample of the new sign), ignoring |v| < hysteresis.
pub fn reversals(t: &[f64], v: &[f64], hysteresis: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut sign = 0i8;
    for (ti, vi) in t.iter().zip(v) {
        let s = if *vi > hysteresis {
            1
        } else if *vi < -hysteresis {
            -1
        } else {
            0
        };
        if s != 0 {
            if sign != 0 && s != sign {
                out.push(*ti);
            }
            sign = s;
        }
    }
    out
}

struct Ctx<'a> {
    rec: &'a Recording,
    t0: Nanos,
    tol: Nanos,
    y0: f64,
    deadband: f64,
}

impl Ctx<'_> {
    fn secs(&self, t: Nanos) -> f64 {
        (t - self.t0) as f64 * 1e-9
    }
    fn loop_of(&self, t: Nanos) -> Loop {
        match lookup(&self.rec.object_desired_pose, t, self.tol) {
            Some(p) => {
                let dy = p.translation.vector.y - self.y0;
                if dy > self.deadband {
                    Loop::Upper
                } else if dy < -self.deadband {
                    Loop::Lower
                } else {
                    Loop::Neither
                }
            }
            None => Loop::Neither,
        }
    }
    fn platform_pose(&self, platform: &str, t: Nanos) -> Option<Isometry3<f64>> {
        let s = self.rec.platforms.get(platform)?;
        let i = s.partition_point(|x| x.0 < t);
        [i.wrapping_sub(1), i]
            .iter()
            .filter_map(|&j| s.get(j))
            .filter(|x| (x.0 - t).abs() <= self.tol)
            .min_by_key(|x| (x.0 - t).abs())
            .map(|x| x.1)
    }
}

fn deviation(
    ctx: &Ctx,
    window: (f64, f64),
    samples: &[(Nanos, Vector3<f64>)],
) -> Option<Deviation> {
    let sel: Vec<&(Nanos, Vector3<f64>)> = samples
        .iter()
        .filter(|(t, _)| {
            let s = ctx.secs(*t);
            s >= window.0 && s <= window.1
        })
        .collect();
    if sel.is_empty() {
        return None;
    }
    let v: Vec<Vector3<f64>> = sel.iter().map(|x| x.1).collect();
    let t: Vec<f64> = sel.iter().map(|x| ctx.secs(x.0)).collect();
    let loops: Vec<Loop> = sel.iter().map(|x| ctx.loop_of(x.0)).collect();
    let st = vec3_stats(&t, &v);
    Some(Deviation {
        samples: v.len(),
        mean: st.mean,
        rms_norm: st.rms_norm,
        max_norm: st.max_norm,
        t_max: st.t_max_norm,
        loops: loop_means(&v, &loops),
    })
}

/// Sensor frame in the end-effector frame from /tf (frames `{arm}_ft_sensor`, `{arm}_ee` with
/// the same parent), at their first common stamp.
fn tf_sensor_offset(rec: &Recording, arm: &str) -> Option<Isometry3<f64>> {
    let s = rec.tf.get(&format!("{arm}_ft_sensor"))?;
    let e = rec.tf.get(&format!("{arm}_ee"))?;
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

/// Analyses one recording.
pub fn analyze(
    rec: &Recording,
    params: &TeamParams,
    cfg: &AnalysisConfig,
) -> Result<(RunReport, RunSeries), AnalysisError> {
    let mut warnings = rec.warnings.clone();
    if params.arms.is_empty() {
        return Err(AnalysisError::Data(
            "the parameters name no arm (grasp.rho / grasp.eta)".into(),
        ));
    }
    for a in &params.arms {
        if rec.arms.get(&a.name).is_none_or(|r| r.wrench.is_empty()) {
            return Err(AnalysisError::Data(format!(
                "{}: no /{}/wrench messages (arms with wrenches in the bag: {:?})",
                rec.source.display(),
                a.name,
                rec.arms
                    .values()
                    .filter(|r| !r.wrench.is_empty())
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
            )));
        }
    }
    for name in rec.arms.keys() {
        if !params.arms.iter().any(|a| &a.name == name) && !rec.arms[name].wrench.is_empty() {
            warnings.push(format!(
                "arm {name} is in the bag but not in the parameters: left out of (24)"
            ));
        }
    }
    let ts = params
        .ts
        .or_else(|| rec.sample_period())
        .ok_or_else(|| AnalysisError::Data("cannot tell the sample period".into()))?;
    let tol = ((ts * 0.5) * 1e9) as Nanos;
    let (t0, t0_source) = rec
        .trajectory_start()
        .ok_or_else(|| AnalysisError::Data("empty recording".into()))?;
    let y0 = lookup(&rec.object_desired_pose, t0, i64::MAX)
        .map(|p| p.translation.vector.y)
        .unwrap_or(0.0);
    let ctx = Ctx {
        rec,
        t0,
        tol,
        y0,
        deadband: cfg.loop_deadband_m,
    };

    // ---- sensor offsets and maps into the object frame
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
                         parameters, no {0}_ft_sensor/{0}_ee in /tf): identity assumed",
                        a.name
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
    let maps: Vec<(UnitQuaternion<f64>, Isometry3<f64>)> = used
        .iter()
        .zip(&offsets)
        .map(|((_, eta), (o, _))| (*eta, *o))
        .collect();
    let rho: Vec<Vector3<f64>> = used.iter().map(|u| u.0).collect();

    // ---- steps with a wrench of every arm
    let first = &rec.arms[&params.arms[0].name].wrench;
    let mut stamps: Vec<Nanos> = Vec::with_capacity(first.len());
    let mut f_o: Vec<Vec<Vector6<f64>>> = vec![Vec::with_capacity(first.len()); n];
    let mut row = vec![Vector6::zeros(); n];
    'steps: for (t, _) in first {
        for (i, a) in params.arms.iter().enumerate() {
            match lookup(&rec.arms[&a.name].wrench, *t, 0) {
                Some(w) => row[i] = sensor_to_object(&maps[i].0, &maps[i].1, w),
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
    let steps = stamps.len();
    let mut int_raw: Vec<Vec<Vector6<f64>>> = vec![Vec::with_capacity(steps); n];
    let mut ext_raw: Vec<Vec<Vector6<f64>>> = vec![Vec::with_capacity(steps); n];
    let mut out = vec![Vector6::zeros(); n];
    let mut fk = vec![Vector6::zeros(); n];
    let mut sum_max = 0.0f64;
    for k in 0..steps {
        for (dst, src) in fk.iter_mut().zip(&f_o) {
            *dst = src[k];
        }
        internal_wrench(&rho, &fk, &mut out).map_err(|e| AnalysisError::Data(e.to_string()))?;
        let s: Vector3<f64> = out.iter().map(lin).sum();
        sum_max = sum_max.max(s.norm());
        for i in 0..n {
            int_raw[i].push(out[i]);
            ext_raw[i].push(fk[i] - out[i]);
        }
    }
    let window_samples = ((cfg.moving_average_s / ts).round() as usize).max(1);
    let int_s: Vec<Vec<Vector6<f64>>> = int_raw
        .iter()
        .map(|x| moving_average6(x, window_samples))
        .collect();
    let ext_s: Vec<Vec<Vector6<f64>>> = ext_raw
        .iter()
        .map(|x| moving_average6(x, window_samples))
        .collect();
    let t_rel: Vec<f64> = stamps.iter().map(|t| ctx.secs(*t)).collect();

    // ---- window
    let motion_end = rec
        .object_desired_twist
        .iter()
        .rev()
        .find(|(_, v)| v.norm() > 1e-9)
        .map(|(t, _)| ctx.secs(*t));
    let window = cfg.window.unwrap_or_else(|| {
        (
            0.0,
            motion_end.unwrap_or_else(|| t_rel.last().copied().unwrap_or(0.0)),
        )
    });
    let in_win: Vec<usize> = (0..steps)
        .filter(|&k| t_rel[k] >= window.0 && t_rel[k] <= window.1)
        .collect();
    if in_win.is_empty() {
        return Err(AnalysisError::Data(format!(
            "no step in the window [{}, {}] s from t_s",
            window.0, window.1
        )));
    }
    let tw: Vec<f64> = in_win.iter().map(|&k| t_rel[k]).collect();
    let loops: Vec<Loop> = in_win.iter().map(|&k| ctx.loop_of(stamps[k])).collect();

    // ---- recorded /object/internal_wrench for comparison
    let mut rec_diff: Vec<Option<f64>> = vec![None; n];
    if !rec.internal_wrench.is_empty() {
        for (k, t) in stamps.iter().enumerate() {
            let Some(m) = lookup(&rec.internal_wrench, *t, 0) else {
                continue;
            };
            for (i, a) in params.arms.iter().enumerate() {
                if let Some(w) = m.arms.iter().find(|w| {
                    w.arm_name == a.name || (w.arm_name.is_empty() && w.arm_id == a.arm_id)
                }) {
                    let f = &w.internal.force;
                    let d = (lin(&int_raw[i][k]) - Vector3::new(f.x, f.y, f.z)).norm();
                    rec_diff[i] = Some(rec_diff[i].map_or(d, |x: f64| x.max(d)));
                }
            }
        }
    }

    // ---- object tracking
    let mut trk: Vec<(Nanos, Vector3<f64>, f64)> = Vec::new();
    for (t, p) in &rec.object_pose {
        if let Some(d) = lookup(&rec.object_desired_pose, *t, 0) {
            let e = p.translation.vector - d.translation.vector;
            let a = (d.rotation.inverse() * p.rotation).angle();
            trk.push((*t, e, a));
        }
    }
    let trk_win: Vec<&(Nanos, Vector3<f64>, f64)> = trk
        .iter()
        .filter(|x| {
            let s = ctx.secs(x.0);
            s >= window.0 && s <= window.1
        })
        .collect();
    let tracking = if trk_win.is_empty() {
        warnings.push("no /object/pose with a /object/desired_pose of the same step".into());
        None
    } else {
        let norms: Vec<f64> = trk_win.iter().map(|x| x.1.norm()).collect();
        let (imax, _) = norms
            .iter()
            .enumerate()
            .fold((0, -1.0), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        let c = |k: usize| rms(&trk_win.iter().map(|x| x.1[k]).collect::<Vec<_>>());
        Some(Tracking {
            samples: norms.len(),
            rms_m: rms(&norms),
            max_m: norms[imax],
            t_max: ctx.secs(trk_win[imax].0),
            rms_xyz: [c(0), c(1), c(2)],
            max_orientation_deg: trk_win.iter().map(|x| x.2).fold(0.0, f64::max).to_degrees(),
        })
    };

    // ---- trajectory
    let des_w: Vec<(f64, Vector3<f64>)> = rec
        .object_desired_twist
        .iter()
        .filter(|(t, _)| {
            let s = ctx.secs(*t);
            s >= window.0 && s <= window.1
        })
        .map(|(t, v)| {
            let r = lookup(&rec.object_desired_pose, *t, tol)
                .map(|p| p.rotation)
                .unwrap_or_else(UnitQuaternion::identity);
            (ctx.secs(*t), r * lin(v))
        })
        .collect();
    let dt_: Vec<f64> = des_w.iter().map(|x| x.0).collect();
    let p0 = lookup(&rec.object_desired_pose, t0, i64::MAX)
        .map(|p| p.translation.vector)
        .unwrap_or_else(Vector3::zeros);
    let mut extent = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for (t, p) in &rec.object_desired_pose {
        let s = ctx.secs(*t);
        if s < window.0 || s > window.1 {
            continue;
        }
        let d = p.translation.vector - p0;
        extent = [
            extent[0].min(d.x),
            extent[1].max(d.x),
            extent[2].min(d.y),
            extent[3].max(d.y),
        ];
    }
    if !extent[0].is_finite() {
        extent = [f64::NAN; 4];
    }
    let trajectory = TrajectoryReport {
        motion_end: motion_end.unwrap_or(f64::NAN),
        extent,
        x_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.x).collect::<Vec<_>>(), 1e-4),
        y_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.y).collect::<Vec<_>>(), 1e-4),
    };

    // ---- per arm
    let obj_at = |t: Nanos| lookup(&rec.object_pose, t, tol).copied();
    let mut arms = Vec::with_capacity(n);
    let mut series_arms = Vec::with_capacity(n);
    let mut max_err = (0.0f64, None::<String>);
    for (i, a) in params.arms.iter().enumerate() {
        let ar = &rec.arms[&a.name];
        let platform = a
            .platform
            .clone()
            .or_else(|| (!ar.ee_frame.is_empty()).then(|| ar.ee_frame.clone()));
        // actual EE world poses
        let mut actual: Vec<(Nanos, Isometry3<f64>)> = Vec::new();
        if let Some(pl) = &platform {
            for (t, pe) in &ar.ee_pose {
                if let Some(wp) = ctx.platform_pose(pl, *t) {
                    actual.push((*t, wp * pe));
                }
            }
        }
        // true grasp
        let (true_grasp, true_src) = match (a.true_rho, a.true_eta) {
            (Some(r), Some(e)) => (
                Some(Isometry3::from_parts(Translation3::from(r), e)),
                "params",
            ),
            _ => {
                let at0 = actual
                    .iter()
                    .find(|(t, _)| *t >= t0)
                    .or(actual.last())
                    .and_then(|(t, we)| obj_at(*t).map(|wo| wo.inverse() * we));
                (at0, "recorded_at_start")
            }
        };
        let true_grasp = match true_grasp {
            Some(g) => g,
            None => {
                warnings.push(format!(
                    "{}: true grasp unknown (no world.grasp_* parameters, no ee_pose + odom + \
                     object pose at t_s): the estimate is taken as the truth",
                    a.name
                ));
                Isometry3::from_parts(Translation3::from(a.rho), a.eta)
            }
        };
        let true_src = if true_src == "recorded_at_start" && actual.is_empty() {
            "estimate"
        } else {
            true_src
        };
        let orient_err = (true_grasp.rotation.inverse() * a.eta).angle().to_degrees();
        if orient_err > max_err.0 {
            max_err = (orient_err, Some(a.name.clone()));
        }
        // ideal path x*_i,d = desired object pose * true grasp
        let ideal: Vec<(Nanos, Isometry3<f64>)> = rec
            .object_desired_pose
            .iter()
            .map(|(t, p)| (*t, p * true_grasp))
            .collect();
        let ideal_at = |t: Nanos| lookup(&ideal, t, 0).copied();
        // commanded x_i,d of (9)
        let mut commanded: Vec<(Nanos, Vector3<f64>)> = Vec::new();
        let mut drift: Vec<(Nanos, Vector3<f64>)> = Vec::new();
        if let Some(start) = lookup(&ideal, t0, i64::MAX).copied() {
            let gt = GraspGeometry::new(true_grasp.translation.vector, true_grasp.rotation);
            let ge = GraspGeometry::new(a.rho, a.eta);
            let mut gd = GraspDrift::new(gt, ge, start);
            let tw: Vec<&(Nanos, Vector6<f64>)> = rec
                .object_desired_twist
                .iter()
                .filter(|(t, _)| *t >= t0)
                .collect();
            for (k, (t, v)) in tw.iter().enumerate() {
                commanded.push((*t, gd.commanded.translation.vector));
                drift.push((*t, gd.drift().fixed_rows::<3>(0).into_owned()));
                if let Some((tn, _)) = tw.get(k + 1) {
                    gd.step(v, (tn - t) as f64 * 1e-9);
                }
            }
        }
        // reference x_i,r by forward kinematics of the joint reference
        let mut reference: Vec<(Nanos, Vector3<f64>)> = Vec::new();
        let mut fk_check = None;
        if let (Some(urdf), Some(root), Some(tip), Some(pl)) =
            (&a.urdf, &a.root_link, &a.tip_link, &platform)
        {
            match coop_model::Model::from_urdf_chain(urdf, root, tip) {
                Ok(model) => {
                    let mut data = coop_model::Data::new(&model);
                    let fid = model.frame_id(tip).expect("tip is in its own chain");
                    let mut fkp = |q: &[f64]| -> Option<Isometry3<f64>> {
                        if q.len() != model.nq() {
                            return None;
                        }
                        coop_model::forward_kinematics(&model, &mut data, q);
                        Some(coop_model::frame_placement(&model, &data, fid))
                    };
                    let mut bad = 0usize;
                    for (t, q) in &ar.joint_reference {
                        match (fkp(q), ctx.platform_pose(pl, *t)) {
                            (Some(pe), Some(wp)) => {
                                reference.push((*t, (wp * pe).translation.vector))
                            }
                            (None, _) => bad += 1,
                            _ => {}
                        }
                    }
                    let mut m = None::<f64>;
                    for (t, q) in ar.joint_states.iter().step_by(10) {
                        if let (Some(pe), Some(e)) = (fkp(q), lookup(&ar.ee_pose, *t, 0)) {
                            let d = (pe.translation.vector - e.translation.vector).norm();
                            m = Some(m.map_or(d, |x| x.max(d)));
                        }
                    }
                    fk_check = m;
                    if bad > 0 {
                        warnings.push(format!(
                            "{}: {bad} joint references with a joint count other than the \
                             model's {}",
                            a.name,
                            model.nq()
                        ));
                    }
                }
                Err(e) => warnings.push(format!("{}: no forward kinematics: {e}", a.name)),
            }
        }
        let dev_vs = |path: &[(Nanos, Vector3<f64>)]| -> Vec<(Nanos, Vector3<f64>)> {
            path.iter()
                .filter_map(|(t, p)| ideal_at(*t).map(|id| (*t, p - id.translation.vector)))
                .collect()
        };
        let actual_pos: Vec<(Nanos, Vector3<f64>)> = actual
            .iter()
            .map(|(t, p)| (*t, p.translation.vector))
            .collect();
        let vs_object: Vec<(Nanos, Vector3<f64>)> = actual
            .iter()
            .filter_map(|(t, p)| {
                obj_at(*t).map(|wo| {
                    (
                        *t,
                        p.translation.vector - (wo * true_grasp).translation.vector,
                    )
                })
            })
            .collect();
        let ee = EeReport {
            commanded_drift: deviation(&ctx, window, &drift),
            reference: deviation(&ctx, window, &dev_vs(&reference)),
            actual: deviation(&ctx, window, &dev_vs(&actual_pos)),
            actual_vs_object: deviation(&ctx, window, &vs_object),
            fk_check_max_m: fk_check,
        };

        // forces in the window
        let fw: Vec<Vector3<f64>> = in_win.iter().map(|&k| lin(&int_s[i][k])).collect();
        let fr: Vec<Vector3<f64>> = in_win.iter().map(|&k| lin(&int_raw[i][k])).collect();
        let tq: Vec<Vector3<f64>> = in_win.iter().map(|&k| ang(&int_s[i][k])).collect();
        let fe: Vec<Vector3<f64>> = in_win.iter().map(|&k| lin(&ext_s[i][k])).collect();
        let st = vec3_stats(&tw, &fw);
        let thr = cfg
            .peak_threshold
            .unwrap_or(st.mean_norm + 2.0 * st.std_norm);
        let norms: Vec<f64> = fw.iter().map(|v| v.norm()).collect();
        let pk = peaks(&tw, &norms, thr, cfg.peak_min_separation_s);
        let (off, src) = offsets[i];
        arms.push(ArmReport {
            name: a.name.clone(),
            arm_id: a.arm_id,
            platform: platform.clone(),
            grasp: GraspReport {
                rho: arr3(&a.rho),
                eta_wxyz: wxyz(&a.eta),
                true_rho: arr3(&true_grasp.translation.vector),
                true_eta_wxyz: wxyz(&true_grasp.rotation),
                true_source: true_src.into(),
                orientation_error_deg: orient_err,
                position_error_m: (true_grasp.translation.vector - a.rho).norm(),
                sensor_in_ee_xyz: arr3(&off.translation.vector),
                sensor_in_ee_rotvec: arr3(&off.rotation.scaled_axis()),
                sensor_offset_source: serde_json::to_value(src)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default(),
            },
            internal_force: st,
            internal_force_raw: vec3_stats(&tw, &fr),
            internal_torque: vec3_stats(&tw, &tq),
            external_force: vec3_stats(&tw, &fe),
            peaks: pk,
            peak_threshold: thr,
            loops: loop_means(&fw, &loops),
            recorded_internal_max_diff: rec_diff[i],
            ee,
        });
        let to_s = |v: &[(Nanos, Vector3<f64>)]| -> Vec<(f64, Vector3<f64>)> {
            v.iter().map(|(t, p)| (ctx.secs(*t), *p)).collect()
        };
        series_arms.push(ArmSeries {
            name: a.name.clone(),
            arm_id: a.arm_id,
            t: t_rel.clone(),
            internal_raw: int_raw[i].clone(),
            internal: int_s[i].clone(),
            external_raw: ext_raw[i].clone(),
            external: ext_s[i].clone(),
            commanded: to_s(&commanded),
            reference: to_s(&reference),
            actual: to_s(&actual_pos),
            drift: to_s(&drift),
            ideal: ideal
                .iter()
                .filter(|(t, _)| *t >= t0)
                .map(|(t, p)| (ctx.secs(*t), p.translation.vector))
                .collect(),
        });
    }

    // ---- platforms
    let mut platforms = Vec::new();
    let mut pl_series = Vec::new();
    for (name, s) in &rec.platforms {
        let sel: Vec<&(Nanos, Isometry3<f64>, Vector6<f64>)> = s
            .iter()
            .filter(|x| {
                let t = ctx.secs(x.0);
                t >= window.0 && t <= window.1
            })
            .collect();
        if sel.is_empty() {
            continue;
        }
        let mut len = 0.0;
        for w in sel.windows(2) {
            len += (w[1].1.translation.vector - w[0].1.translation.vector)
                .xy()
                .norm();
        }
        let yaw: Vec<f64> = sel.iter().map(|x| x.1.rotation.euler_angles().2).collect();
        let yaw_min = yaw.iter().copied().fold(f64::INFINITY, f64::min);
        let yaw_max = yaw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let vw: Vec<Vector3<f64>> = sel.iter().map(|x| x.1.rotation * lin(&x.2)).collect();
        let tt: Vec<f64> = sel.iter().map(|x| ctx.secs(x.0)).collect();
        // EE centre of its arms in the platform frame
        let mine: Vec<&str> = arms
            .iter()
            .filter(|a| a.platform.as_deref() == Some(name.as_str()))
            .map(|a| a.name.as_str())
            .collect();
        let mut centres: Vec<[f64; 2]> = Vec::new();
        if mine.len() >= 2 {
            let first = &rec.arms[mine[0]].ee_pose;
            for (t, p) in first {
                let s = ctx.secs(*t);
                if s < window.0 || s > window.1 {
                    continue;
                }
                let others: Option<Vec<Vector3<f64>>> = mine[1..]
                    .iter()
                    .map(|m| lookup(&rec.arms[*m].ee_pose, *t, 0).map(|q| q.translation.vector))
                    .collect();
                if let Some(o) = others {
                    let c = (p.translation.vector + o.iter().sum::<Vector3<f64>>())
                        / (1 + o.len()) as f64;
                    centres.push([c.x, c.y]);
                }
            }
        }
        let (cm, cs) = if centres.is_empty() {
            (None, None)
        } else {
            let (mx, sx) = mean_std(&centres.iter().map(|c| c[0]).collect::<Vec<_>>());
            let (my, sy) = mean_std(&centres.iter().map(|c| c[1]).collect::<Vec<_>>());
            (Some([mx, my]), Some([sx, sy]))
        };
        platforms.push(PlatformReport {
            name: name.clone(),
            samples: sel.len(),
            path_length_m: len,
            displacement_m: (sel.last().unwrap().1.translation.vector
                - sel[0].1.translation.vector)
                .xy()
                .norm(),
            max_speed: vw.iter().map(|v| v.xy().norm()).fold(0.0, f64::max),
            max_yaw_rate: sel.iter().map(|x| x.2[5].abs()).fold(0.0, f64::max),
            yaw_range_deg: (yaw_max - yaw_min).to_degrees(),
            x_reversals: reversals(&tt, &vw.iter().map(|v| v.x).collect::<Vec<_>>(), 2e-3),
            ee_centre_mean: cm,
            ee_centre_std: cs,
        });
        pl_series.push((
            name.clone(),
            s.iter()
                .map(|x| {
                    (
                        ctx.secs(x.0),
                        x.1.translation.vector.x,
                        x.1.translation.vector.y,
                        x.1.rotation.euler_angles().2,
                    )
                })
                .collect(),
        ));
    }

    let offset_desc = {
        let mut by: BTreeMap<String, Vec<&str>> = BTreeMap::new();
        for (a, (_, s)) in params.arms.iter().zip(&offsets) {
            let k = serde_json::to_value(s)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default();
            by.entry(k).or_default().push(&a.name);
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
            if cfg.use_true_grasp {
                "true"
            } else {
                "estimated"
            },
            srcs.join("; ")
        )
    };

    let report = RunReport {
        schema: RUN_SCHEMA.into(),
        run_name: cfg.run_name.clone(),
        source: Source {
            bag: rec.source.display().to_string(),
            files: rec.files.iter().map(|f| f.display().to_string()).collect(),
            topics: rec.topics.iter().map(TopicCount::from).collect(),
            params_files: params
                .files
                .iter()
                .map(|f| f.display().to_string())
                .collect(),
        },
        settings: Settings {
            ts,
            moving_average_s: cfg.moving_average_s,
            moving_average_samples: window_samples,
            peak_threshold: cfg.peak_threshold,
            peak_min_separation_s: cfg.peak_min_separation_s,
            loop_deadband_m: cfg.loop_deadband_m,
            wrench_transform: offset_desc,
        },
        timing: Timing {
            t_start_abs: t0 as f64 * 1e-9,
            t_start_source: t0_source.into(),
            window: [window.0, window.1],
            steps: in_win.len(),
        },
        variant: Variant {
            biased: max_err.0 > 1.0,
            max_grasp_orientation_error_deg: max_err.0,
            biased_arm: if max_err.0 > 1.0 { max_err.1 } else { None },
        },
        arms,
        internal_force_sum_max: sum_max,
        object_tracking: tracking,
        trajectory,
        platforms,
        figures: Vec::new(),
        warnings,
        deployment: cfg.deployment.clone(),
        completeness: None,
    };
    let series = RunSeries {
        run_name: cfg.run_name.clone(),
        arms: series_arms,
        object_desired: rec
            .object_desired_pose
            .iter()
            .filter(|(t, _)| *t >= t0)
            .map(|(t, p)| (ctx.secs(*t), p.translation.vector))
            .collect(),
        object_actual: rec
            .object_pose
            .iter()
            .filter(|(t, _)| *t >= t0)
            .map(|(t, p)| (ctx.secs(*t), p.translation.vector))
            .collect(),
        tracking_error: trk.iter().map(|x| (ctx.secs(x.0), x.1.norm())).collect(),
        platforms: pl_series,
        window,
    };
    Ok((report, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversal_times_with_hysteresis() {
        let t: Vec<f64> = (0..8).map(|k| k as f64).collect();
        let v = [1.0, 0.5, 0.0, -0.001, -1.0, -1.0, 0.002, 1.0];
        assert_eq!(reversals(&t, &v, 0.01), vec![4.0, 7.0]);
    }

    #[test]
    fn loop_means_split() {
        let v = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(3.0, 0.0, 0.0),
            Vector3::new(-2.0, 0.0, 0.0),
        ];
        let l = loop_means(&v, &[Loop::Upper, Loop::Upper, Loop::Lower]);
        assert_eq!(l.upper[0], 2.0);
        assert_eq!(l.lower[0], -2.0);
        assert_eq!((l.upper_samples, l.lower_samples), (2, 1));
    }
}

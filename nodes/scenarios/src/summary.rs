//! The numbers of one scenario run ([`Summary`]): internal forces smoothed by 300 ms, path error,
//! estimate errors against the true grasps, push deflections.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::run::{ArmSamples, Estimate, Run};
use crate::signals::{moving_average, settling_time, vector_std, window_mean};
use crate::truth::TrueGrasps;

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
    /// The world file the run's truth came from (`summarize --world`; the profile is in its name).
    #[serde(default)]
    pub world: String,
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

/// One arm's grasp estimate against its true grasp.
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

/// Times are sim time from step 0 (the stamps), so the push windows (world time) and settling
/// times do not depend on when the recorder caught the first sample.
const T0: f64 = 0.0;

/// The samples at least 0.1 s apart (the first of each 0.1 s), for the figures and tables.
fn decimated<T: Copy>(samples: &[T], t: impl Fn(&T) -> f64) -> Vec<T> {
    let mut series = vec![];
    let mut next = f64::NEG_INFINITY;
    for x in samples {
        if t(x) >= next {
            series.push(*x);
            next = t(x) + 0.1;
        }
    }
    series
}

/// One arm's internal-force figures, with the peak of its smoothed |f_int| in the first 10 s and
/// its last sample time.
fn arm_forces(arm: &ArmSamples) -> (ArmForces, f64, f64) {
    let t: Vec<f64> = arm.iter().map(|x| x.0 - T0).collect();
    let f: Vec<Vector3<f64>> = arm.iter().map(|x| x.1).collect();
    let sm = moving_average(&t, &f, 0.3);
    let (mut peak, mut peak_t, mut peak_10s) = (0.0, 0.0, 0.0f64);
    for (ti, v) in t.iter().zip(&sm) {
        if v.norm() > peak {
            peak = v.norm();
            peak_t = *ti;
        }
        if *ti <= 10.0 {
            peak_10s = peak_10s.max(v.norm());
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
    let norms: Vec<(f64, f64)> = t.iter().zip(&sm).map(|(ti, v)| (*ti, v.norm())).collect();
    let forces = ArmForces {
        peak,
        peak_time: peak_t,
        std: vector_std(&sm),
        measured_end: [m.x, m.y, m.z],
        end: sm.last().map_or(0.0, |v| v.norm()),
        series: decimated(&norms, |x| x.0),
    };
    (forces, peak_10s, tend)
}

/// Max and RMS of the object position error at the stamps both poses have (m).
fn path_error(run: &Run) -> (f64, f64) {
    let desired: BTreeMap<i64, Isometry3<f64>> = run
        .desired_pose
        .iter()
        .map(|(t, p)| ((t * 1e6).round() as i64, *p))
        .collect();
    let mut max = 0.0f64;
    let mut sq = 0.0;
    let mut n = 0usize;
    for (t, p) in &run.object_pose {
        if let Some(d) = desired.get(&((t * 1e6).round() as i64)) {
            let e = (p.translation.vector - d.translation.vector).norm();
            max = max.max(e);
            sq += e * e;
            n += 1;
        }
    }
    (max, if n > 0 { (sq / n as f64).sqrt() } else { 0.0 })
}

/// One arm's estimates against its true grasp (rho, eta).
fn estimate_summary(
    est: &[Estimate],
    rho: &Vector3<f64>,
    eta: &UnitQuaternion<f64>,
) -> EstimateSummary {
    let err: Vec<(f64, f64, f64)> = est
        .iter()
        .map(|e| {
            (
                e.t - T0,
                e.eta.angle_to(eta).to_degrees(),
                (e.rho - rho).norm(),
            )
        })
        .collect();
    let a: Vec<(f64, f64)> = err.iter().map(|x| (x.0, x.1)).collect();
    let r: Vec<(f64, f64)> = err.iter().map(|x| (x.0, x.2)).collect();
    EstimateSummary {
        angle_error_start_deg: err.first().map_or(0.0, |x| x.1),
        angle_error_end_deg: err.last().map_or(0.0, |x| x.1),
        angle_settle_time: settling_time(&a, 0.5),
        rho_error_start: err.first().map_or(0.0, |x| x.2),
        rho_error_end: err.last().map_or(0.0, |x| x.2),
        rho_settle_time: settling_time(&r, 0.01),
        converged_time: est.iter().find(|e| e.converged).map(|e| e.t - T0),
        series: decimated(&err, |x| x.0),
    }
}

/// Mean object displacement in x (m) over the force push and in yaw (rad) over the torque push,
/// against the mean pose `before`; the sim's trace where read, else the recorded object pose.
fn push_deflections(run: &Run, [before, fw, tw]: [(f64, f64); 3]) -> (Option<f64>, Option<f64>) {
    let src = if run.object_trace.is_empty() {
        &run.object_pose
    } else {
        &run.object_trace
    };
    let p: Vec<(f64, Isometry3<f64>)> = src.iter().map(|(t, p)| (t - T0, *p)).collect();
    let x0 = window_mean(&p, before.0, before.1, |q| q.translation.x);
    let y0 = window_mean(&p, before.0, before.1, |q| q.rotation.euler_angles().2);
    let x1 = window_mean(&p, fw.0, fw.1, |q| q.translation.x);
    let y1 = window_mean(&p, tw.0, tw.1, |q| q.rotation.euler_angles().2);
    (
        x0.zip(x1).map(|(a, b)| b - a),
        y0.zip(y1).map(|(a, b)| b - a),
    )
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
    let mut s = Summary {
        scenario: scenario.into(),
        variant: variant.into(),
        ..Default::default()
    };
    for arm in &run.internal {
        let (forces, peak_10s, tend) = arm_forces(arm);
        s.peak_internal_force_10s = s.peak_internal_force_10s.max(peak_10s);
        s.duration = s.duration.max(tend);
        s.peak_internal_force = s.peak_internal_force.max(forces.peak);
        s.arms.push(forces);
    }
    (s.path_error_max, s.path_error_rms) = path_error(run);
    for (name, est) in &run.estimates {
        if let Some((rho, eta)) = truth.get(name) {
            s.estimates
                .insert(name.clone(), estimate_summary(est, rho, eta));
        }
    }
    if let Some(windows) = push_windows {
        (s.push_deflection_x, s.push_deflection_yaw) = push_deflections(run, windows);
    }
    s
}

//! The object's tracking of its desired path, and the shape of the desired path itself (extent,
//! reversals of the desired velocity) over the window.

use coop_graph::topics;
use nalgebra::{UnitQuaternion, Vector3};

use super::statistics::{lin, reversals};
use super::timeline::Timeline;
use crate::recording::{lookup, Nanos};
use crate::schema::{Tracking, TrajectoryReport};
use crate::stats::rms;

/// (stamp, position error, orientation error in rad) of the object against its desired pose.
pub(super) type TrackingSample = (Nanos, Vector3<f64>, f64);

/// The object's tracking errors at every step with both poses, and their statistics over the
/// window (`None`, with a warning, when no such step is in the window).
pub(super) fn object_tracking(
    tl: &Timeline,
    window: (f64, f64),
    warnings: &mut Vec<String>,
) -> (Vec<TrackingSample>, Option<Tracking>) {
    let rec = tl.rec;
    let mut trk: Vec<TrackingSample> = Vec::new();
    for (t, p) in &rec.object_pose {
        if let Some(d) = lookup(&rec.object_desired_pose, *t, 0) {
            let e = p.translation.vector - d.translation.vector;
            let a = (d.rotation.inverse() * p.rotation).angle();
            trk.push((*t, e, a));
        }
    }
    let trk_win: Vec<&TrackingSample> = trk.iter().filter(|x| tl.within(window, x.0)).collect();
    let tracking = if trk_win.is_empty() {
        warnings.push(format!(
            "no {} with a {} of the same step",
            topics::OBJECT_POSE,
            topics::OBJECT_DESIRED_POSE
        ));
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
            t_max: tl.secs(trk_win[imax].0),
            rms_xyz: [c(0), c(1), c(2)],
            max_orientation_deg: trk_win.iter().map(|x| x.2).fold(0.0, f64::max).to_degrees(),
        })
    };
    (trk, tracking)
}

/// The desired path over the window: its x/y extent about the start and the reversals of the
/// desired world velocity.
pub(super) fn trajectory_report(
    tl: &Timeline,
    window: (f64, f64),
    motion_end: Option<f64>,
) -> TrajectoryReport {
    let rec = tl.rec;
    let des_w: Vec<(f64, Vector3<f64>)> = rec
        .object_desired_twist
        .iter()
        .filter(|(t, _)| tl.within(window, *t))
        .map(|(t, v)| {
            let r = lookup(&rec.object_desired_pose, *t, tl.tol)
                .map(|p| p.rotation)
                .unwrap_or_else(UnitQuaternion::identity);
            (tl.secs(*t), r * lin(v))
        })
        .collect();
    let dt_: Vec<f64> = des_w.iter().map(|x| x.0).collect();
    let p0 = lookup(&rec.object_desired_pose, tl.t0, i64::MAX)
        .map(|p| p.translation.vector)
        .unwrap_or_else(Vector3::zeros);
    let mut extent = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for (t, p) in &rec.object_desired_pose {
        if !tl.within(window, *t) {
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
    // the whole desired path from t_s (not the window): its length so far over its peak speed
    let (ts, speeds): (Vec<f64>, Vec<f64>) = rec
        .object_desired_twist
        .iter()
        .map(|(t, v)| (tl.secs(*t), lin(v).norm()))
        .filter(|(t, _)| *t >= 0.0)
        .unzip();
    TrajectoryReport {
        motion_end: motion_end.unwrap_or(f64::NAN),
        extent,
        x_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.x).collect::<Vec<_>>(), 1e-4),
        y_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.y).collect::<Vec<_>>(), 1e-4),
        task_time: task_time(&ts, &speeds, TASK_TIME_EVERY_S),
    }
}

/// Spacing of the samples of [`TrajectoryReport::task_time`], s.
const TASK_TIME_EVERY_S: f64 = 0.1;

/// The paper's time axis ([`TrajectoryReport::task_time`]) from the desired speed `speed(t)` (`t`
/// ascending, s from t_s): `[t, s(t) / v_max]` every `every` seconds, `s` the trapezoidal integral of the
/// speed from the first sample, `v_max` its largest value. Empty when the path does not move.
pub(super) fn task_time(t: &[f64], speed: &[f64], every: f64) -> Vec<[f64; 2]> {
    let v_max = speed.iter().copied().fold(0.0, f64::max);
    if t.is_empty() || v_max <= 0.0 {
        return vec![];
    }
    let mut out = vec![[t[0], 0.0]];
    let mut s = 0.0;
    for i in 1..t.len().min(speed.len()) {
        s += 0.5 * (speed[i] + speed[i - 1]) * (t[i] - t[i - 1]);
        if t[i] - out[out.len() - 1][0] >= every - 1e-9 {
            out.push([t[i], s / v_max]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::task_time;
    use crate::schema::TrajectoryReport;
    use coop_control::trajectory::{FigureEight, Trajectory};

    /// The paper's figure eight with its 1 s ramps: after the ramp every event sits 0.5 s later than on the
    /// paper's unramped 40 s axis, which is the figure's own phase over its rate (closed form, phi / omega).
    #[test]
    fn the_ramped_figure_eights_task_time_is_its_phase_over_its_rate() {
        let f = FigureEight::paper();
        let dt = 0.001;
        let t: Vec<f64> = (0..=(f.duration() / dt).round() as usize)
            .map(|k| k as f64 * dt)
            .collect();
        let v: Vec<f64> = t.iter().map(|t| f.sample(*t).twist.xyz().norm()).collect();
        let m = task_time(&t, &v, 0.1);
        let traj = TrajectoryReport {
            motion_end: f.duration(),
            extent: [0.0; 4],
            x_reversals: vec![],
            y_reversals: vec![],
            task_time: m,
        };
        let omega = std::f64::consts::TAU / f.period;
        for tq in [0.3, 0.7, 2.0, 15.5, 20.5, 36.5, 40.6] {
            let want = f.phase(tq).0 / omega;
            let got = traj.to_task_time(tq);
            assert!(
                (got - want).abs() < 2e-4,
                "t = {tq}: {got} vs phi/omega = {want}"
            );
        }
        // the paper's 15 s and 36 s are our 15.5 s and 36.5 s
        assert!((traj.to_task_time(15.5) - 15.0).abs() < 2e-4);
        assert!((traj.to_task_time(36.5) - 36.0).abs() < 2e-4);
        // past the end: held at 2 T
        assert!((traj.to_task_time(50.0) - 40.0).abs() < 2e-4);
    }

    #[test]
    fn without_motion_or_samples_the_task_time_is_the_identity() {
        assert!(task_time(&[0.0, 1.0], &[0.0, 0.0], 0.1).is_empty());
        let traj = TrajectoryReport {
            motion_end: f64::NAN,
            extent: [0.0; 4],
            x_reversals: vec![],
            y_reversals: vec![],
            task_time: vec![],
        };
        assert_eq!(traj.to_task_time(12.5), 12.5);
    }
}

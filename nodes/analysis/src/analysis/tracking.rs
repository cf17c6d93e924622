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
    TrajectoryReport {
        motion_end: motion_end.unwrap_or(f64::NAN),
        extent,
        x_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.x).collect::<Vec<_>>(), 1e-4),
        y_reversals: reversals(&dt_, &des_w.iter().map(|x| x.1.y).collect::<Vec<_>>(), 1e-4),
    }
}

//! The mobile platforms over the window: path length, displacement, speeds, yaw, x reversals,
//! and the centre of their arms' end effectors in the platform frame.

use nalgebra::{Isometry3, Vector3, Vector6};

use super::series::PlatformSample;
use super::statistics::{lin, reversals};
use super::timeline::Timeline;
use crate::recording::{lookup, Nanos};
use crate::schema::{ArmReport, PlatformReport};
use crate::stats::mean_std;

/// An odometry sample: stamp, world pose, twist (linear; angular) in the platform frame.
type Odom = (Nanos, Isometry3<f64>, Vector6<f64>);

/// Mean and std (x, y) of the centre of a platform's end effectors (platform frame) over the
/// window, at the steps where all of them have an ee_pose; `None` for fewer than two arms.
fn ee_centre(
    tl: &Timeline,
    window: (f64, f64),
    platform: &str,
    arms: &[ArmReport],
) -> (Option<[f64; 2]>, Option<[f64; 2]>) {
    let rec = tl.rec;
    let mine: Vec<&str> = arms
        .iter()
        .filter(|a| a.platform.as_deref() == Some(platform))
        .map(|a| a.name.as_str())
        .collect();
    let mut centres: Vec<[f64; 2]> = Vec::new();
    if mine.len() >= 2 {
        let first = &rec.arms[mine[0]].ee_pose;
        for (t, p) in first {
            if !tl.within(window, *t) {
                continue;
            }
            let others: Option<Vec<Vector3<f64>>> = mine[1..]
                .iter()
                .map(|m| lookup(&rec.arms[*m].ee_pose, *t, 0).map(|q| q.translation.vector))
                .collect();
            if let Some(o) = others {
                let c =
                    (p.translation.vector + o.iter().sum::<Vector3<f64>>()) / (1 + o.len()) as f64;
                centres.push([c.x, c.y]);
            }
        }
    }
    if centres.is_empty() {
        (None, None)
    } else {
        let (mx, sx) = mean_std(&centres.iter().map(|c| c[0]).collect::<Vec<_>>());
        let (my, sy) = mean_std(&centres.iter().map(|c| c[1]).collect::<Vec<_>>());
        (Some([mx, my]), Some([sx, sy]))
    }
}

/// The report of platform `name` from its true poses `s` (ground truth, else odometry; `None`: no sample in the
/// window), with its odometry's drift from the truth where both were recorded.
fn platform_report(
    tl: &Timeline,
    window: (f64, f64),
    name: &str,
    s: &[Odom],
    arms: &[ArmReport],
) -> Option<PlatformReport> {
    let sel: Vec<&Odom> = s.iter().filter(|x| tl.within(window, x.0)).collect();
    if sel.is_empty() {
        return None;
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
    let tt: Vec<f64> = sel.iter().map(|x| tl.secs(x.0)).collect();
    let (cm, cs) = ee_centre(tl, window, name, arms);
    // the odometry against the truth at the last truth sample of the window
    let end = sel.last().unwrap();
    let drift = tl
        .rec
        .odometry
        .get(name)
        .and_then(|o| o.iter().rev().find(|x| x.0 <= end.0))
        .map(|o| {
            (
                (o.1.translation.vector - end.1.translation.vector)
                    .xy()
                    .norm(),
                o.1.rotation.angle_to(&end.1.rotation).to_degrees(),
            )
        });
    Some(PlatformReport {
        odometry_drift_m: drift.map(|d| d.0),
        odometry_drift_deg: drift.map(|d| d.1),
        name: name.to_string(),
        samples: sel.len(),
        path_length_m: len,
        displacement_m: (sel.last().unwrap().1.translation.vector - sel[0].1.translation.vector)
            .xy()
            .norm(),
        max_speed: vw.iter().map(|v| v.xy().norm()).fold(0.0, f64::max),
        max_yaw_rate: sel.iter().map(|x| x.2[5].abs()).fold(0.0, f64::max),
        yaw_range_deg: (yaw_max - yaw_min).to_degrees(),
        x_reversals: reversals(&tt, &vw.iter().map(|v| v.x).collect::<Vec<_>>(), 2e-3),
        ee_centre_mean: cm,
        ee_centre_std: cs,
    })
}

/// The reports of the platforms with odometry in the window, and their whole (t, x, y, yaw)
/// paths for the plots.
pub(super) fn platforms(
    tl: &Timeline,
    window: (f64, f64),
    arms: &[ArmReport],
) -> (Vec<PlatformReport>, Vec<(String, Vec<PlatformSample>)>) {
    let mut reports = Vec::new();
    let mut series = Vec::new();
    for (name, s) in &tl.rec.platforms {
        let Some(r) = platform_report(tl, window, name, s, arms) else {
            continue;
        };
        reports.push(r);
        series.push((
            name.clone(),
            s.iter()
                .map(|x| {
                    (
                        tl.secs(x.0),
                        x.1.translation.vector.x,
                        x.1.translation.vector.y,
                        x.1.rotation.euler_angles().2,
                    )
                })
                .collect(),
        ));
    }
    (reports, series)
}

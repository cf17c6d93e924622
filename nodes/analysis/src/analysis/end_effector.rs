//! One arm's end-effector paths in the world: actual x_i (ee_pose on the platform's odometry), the
//! ideal x*_i,d (desired object pose times the true grasp), the commanded x_i,d of (9) and its
//! drift, the reference x_i,r (forward kinematics of the joint reference); their deviations.

use coop_control::grasp::{GraspDrift, GraspGeometry};
use nalgebra::{Isometry3, Translation3, Vector3, Vector6};

use super::statistics::deviation;
use super::timeline::Timeline;
use crate::params::ArmParams;
use crate::recording::{lookup, ArmRecording, Nanos};
use crate::schema::EeReport;

/// A path of positions (stamp, world position or difference).
type Path3 = Vec<(Nanos, Vector3<f64>)>;

/// One arm's end-effector paths, world frame.
pub(super) struct EePaths {
    /// The platform the arm is mounted on (parameters, else the ee_pose frame).
    pub platform: Option<String>,
    /// The true grasp and where it came from (`params`, `recorded_at_start`, `estimate`).
    pub true_grasp: Isometry3<f64>,
    pub true_source: &'static str,
    pub actual: Vec<(Nanos, Isometry3<f64>)>,
    pub ideal: Vec<(Nanos, Isometry3<f64>)>,
    /// Commanded x_i,d of (9) and its drift Delta x_i (position part).
    pub commanded: Path3,
    pub drift: Path3,
    pub reference: Path3,
    /// Largest |FK(joint_states) - ee_pose| (m) over every 10th joint state.
    pub fk_check: Option<f64>,
}

/// The end-effector paths of arm `a`; warns where the true grasp or the model is missing.
pub(super) fn ee_paths(tl: &Timeline, a: &ArmParams, warnings: &mut Vec<String>) -> EePaths {
    let ar = &tl.rec.arms[&a.name];
    let platform = a
        .platform
        .clone()
        .or_else(|| (!ar.ee_frame.is_empty()).then(|| ar.ee_frame.clone()));
    // actual EE world poses
    let mut actual: Vec<(Nanos, Isometry3<f64>)> = Vec::new();
    if let Some(pl) = &platform {
        for (t, pe) in &ar.ee_pose {
            if let Some(wp) = tl.platform_pose(pl, *t) {
                actual.push((*t, wp * pe));
            }
        }
    }
    let (true_grasp, true_source) = true_grasp(tl, a, &actual, warnings);
    // ideal path x*_i,d = desired object pose * true grasp
    let ideal: Vec<(Nanos, Isometry3<f64>)> = tl
        .rec
        .object_desired_pose
        .iter()
        .map(|(t, p)| (*t, p * true_grasp))
        .collect();
    let (commanded, drift) = commanded_path(tl, a, &true_grasp, &ideal);
    let (reference, fk_check) = match &platform {
        Some(pl) => reference_path(tl, a, ar, pl, warnings),
        None => (Vec::new(), None),
    };
    EePaths {
        platform,
        true_grasp,
        true_source,
        actual,
        ideal,
        commanded,
        drift,
        reference,
        fk_check,
    }
}

/// The true grasp: from the parameters, else the recorded end effector in the object frame at
/// t_s, else (with a warning) the estimate.
fn true_grasp(
    tl: &Timeline,
    a: &ArmParams,
    actual: &[(Nanos, Isometry3<f64>)],
    warnings: &mut Vec<String>,
) -> (Isometry3<f64>, &'static str) {
    let (true_grasp, true_src) = match (a.true_rho, a.true_eta) {
        (Some(r), Some(e)) => (
            Some(Isometry3::from_parts(Translation3::from(r), e)),
            "params",
        ),
        _ => {
            let at0 = actual
                .iter()
                .find(|(t, _)| *t >= tl.t0)
                .or(actual.last())
                .and_then(|(t, we)| object_at(tl, *t).map(|wo| wo.inverse() * we));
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
    (true_grasp, true_src)
}

/// The recorded object pose at `t` (within T_s / 2).
fn object_at(tl: &Timeline, t: Nanos) -> Option<Isometry3<f64>> {
    lookup(&tl.rec.object_pose, t, tl.tol).copied()
}

/// The commanded x_i,d of (9) and its drift from the ideal path, integrated from the desired
/// object twist from t_s on with the estimated and the true grasp.
fn commanded_path(
    tl: &Timeline,
    a: &ArmParams,
    true_grasp: &Isometry3<f64>,
    ideal: &[(Nanos, Isometry3<f64>)],
) -> (Path3, Path3) {
    let mut commanded: Path3 = Vec::new();
    let mut drift: Path3 = Vec::new();
    if let Some(start) = lookup(ideal, tl.t0, i64::MAX).copied() {
        let gt = GraspGeometry::new(true_grasp.translation.vector, true_grasp.rotation);
        let ge = GraspGeometry::new(a.rho, a.eta);
        let mut gd = GraspDrift::new(gt, ge, start);
        let tw: Vec<&(Nanos, Vector6<f64>)> = tl
            .rec
            .object_desired_twist
            .iter()
            .filter(|(t, _)| *t >= tl.t0)
            .collect();
        for (k, (t, v)) in tw.iter().enumerate() {
            commanded.push((*t, gd.commanded.translation.vector));
            drift.push((*t, gd.drift().fixed_rows::<3>(0).into_owned()));
            if let Some((tn, _)) = tw.get(k + 1) {
                gd.step(v, (tn - t) as f64 * 1e-9);
            }
        }
    }
    (commanded, drift)
}

/// The reference x_i,r by forward kinematics of the joint reference on platform `pl`, and the
/// check of the model against the recorded ee_pose; empty where the parameters name no model.
fn reference_path(
    tl: &Timeline,
    a: &ArmParams,
    ar: &ArmRecording,
    pl: &str,
    warnings: &mut Vec<String>,
) -> (Path3, Option<f64>) {
    let mut reference: Path3 = Vec::new();
    let mut fk_check = None;
    if let (Some(urdf), Some(root), Some(tip)) = (&a.urdf, &a.root_link, &a.tip_link) {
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
                    match (fkp(q), tl.platform_pose(pl, *t)) {
                        (Some(pe), Some(wp)) => reference.push((*t, (wp * pe).translation.vector)),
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
    (reference, fk_check)
}

/// Deviations over the window: commanded drift (9), reference and actual against the ideal
/// path, actual against the recorded object pose times the true grasp.
pub(super) fn ee_report(tl: &Timeline, window: (f64, f64), paths: &EePaths) -> EeReport {
    let ideal_at = |t: Nanos| lookup(&paths.ideal, t, 0).copied();
    let dev_vs = |path: &[(Nanos, Vector3<f64>)]| -> Path3 {
        path.iter()
            .filter_map(|(t, p)| ideal_at(*t).map(|id| (*t, p - id.translation.vector)))
            .collect()
    };
    let vs_object: Path3 = paths
        .actual
        .iter()
        .filter_map(|(t, p)| {
            object_at(tl, *t).map(|wo| {
                (
                    *t,
                    p.translation.vector - (wo * paths.true_grasp).translation.vector,
                )
            })
        })
        .collect();
    EeReport {
        commanded_drift: deviation(tl, window, &paths.drift),
        reference: deviation(tl, window, &dev_vs(&paths.reference)),
        actual: deviation(tl, window, &dev_vs(&actual_positions(paths))),
        actual_vs_object: deviation(tl, window, &vs_object),
        fk_check_max_m: paths.fk_check,
    }
}

/// The actual end-effector world positions.
pub(super) fn actual_positions(paths: &EePaths) -> Path3 {
    paths
        .actual
        .iter()
        .map(|(t, p)| (*t, p.translation.vector))
        .collect()
}

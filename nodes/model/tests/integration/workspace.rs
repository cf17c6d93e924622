//! The robot descriptions put the paper's grasp points (0.80 m ahead of the platform centre, z = 0.90 m,
//! |y| = 0.24..0.28 m, gripper pointing forward) well inside each arm's workspace: damped least-squares IK
//! on our own FK / Jacobian converges there with every joint at least 10 degrees inside its limits.

#![allow(clippy::needless_range_loop)]

use crate::common;

use coop_model::{forward_kinematics, frame_jacobian, frame_placement, Data, Model};
use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3, Vector6};

fn solve_ik(model: &Model, frame: &str, target: Vector3<f64>, q0: &[f64]) -> Option<Vec<f64>> {
    let fid = model.frame_id(frame).unwrap();
    let mut data = Data::new(model);
    let mut jac = DMatrix::zeros(6, 7);
    let mut q = q0.to_vec();
    for _ in 0..400 {
        forward_kinematics(model, &mut data, &q);
        let pose = frame_placement(model, &data, fid);
        let ep = target - pose.translation.vector;
        let er = (UnitQuaternion::identity() * pose.rotation.inverse()).scaled_axis();
        let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
        if e.norm() < 1e-9 {
            return Some(q);
        }
        frame_jacobian(model, &mut data, &q, fid, &mut jac);
        let jjt = &jac * jac.transpose() + DMatrix::identity(6, 6) * 1e-4;
        let y = jjt
            .cholesky()?
            .solve(&DVector::from_column_slice(e.as_slice()));
        let dq = jac.transpose() * y;
        for i in 0..7 {
            q[i] = (q[i] + 0.5 * dq[i]).clamp(
                model.lower_position_limits()[i] * 0.95,
                model.upper_position_limits()[i] * 0.95,
            );
        }
    }
    None
}

#[test]
fn grasp_points_are_reachable_with_margin() {
    let d = std::f64::consts::PI / 180.0;
    for (file, arm) in [("robot1.urdf", "iiwa"), ("robot2.urdf", "lwr")] {
        for (side, sy) in [("left", 1.0), ("right", -1.0)] {
            let model = Model::from_urdf_chain(
                common::urdf(file),
                "base_link",
                &format!("{side}_{arm}_ee"),
            )
            .unwrap();
            for (x, y) in [(0.80, 0.24), (0.80, 0.28), (0.72, 0.26), (0.88, 0.26)] {
                let target = Vector3::new(x, sy * y, 0.90);
                let seeds = [
                    [0.0, 40.0, 0.0, 80.0, 0.0, 50.0, 0.0],
                    [0.0, -40.0, 0.0, -80.0, 0.0, -50.0, 0.0],
                ];
                let sol = seeds.iter().find_map(|s| {
                    let q0: Vec<f64> = s.iter().map(|v| v * d).collect();
                    solve_ik(&model, &format!("{side}_{arm}_ee"), target, &q0)
                });
                let q = sol
                    .unwrap_or_else(|| panic!("{file} {side}: grasp point {target:?} not reached"));
                for i in 0..7 {
                    let m = (q[i] - model.lower_position_limits()[i])
                        .min(model.upper_position_limits()[i] - q[i]);
                    assert!(
                        m > 10.0 * d,
                        "{file} {side} {target:?}: joint {} only {:.1} deg inside its limit",
                        i + 1,
                        m / d
                    );
                }
            }
        }
    }
}

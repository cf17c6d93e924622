//! Initial inverse kinematics: damped least squares on `coop_model::frame_jacobian`.
//!
//! Closed-loop DLS iteration `dq = J^T (J J^T + lambda^2 I)^-1 e` on the pose error
//! `e = (p_t - p; log(R_t R^T))` (base-aligned, matching the LOCAL_WORLD_ALIGNED Jacobian), with a null-space
//! pull towards the seed configuration (keeps the redundant 7-DoF arm near the chosen elbow/wrist posture),
//! a step-length limit and clamping to the joint limits. Used once at construction (allocates).

use coop_model::{frame_jacobian, frame_placement, Data, FrameId, Model};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, Vector6};

/// Result of [`solve_pose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// Final position error, m.
    pub position_error: f64,
    /// Final orientation error, rad.
    pub orientation_error: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

/// Pose error `(p_t - p; log(R_t R^T))`.
pub fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Moves `q` (seed in, solution out) so that `frame` reaches `target` (base frame).
pub fn solve_pose(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    target: &Isometry3<f64>,
    q: &mut DVector<f64>,
    tolerance: f64,
    max_iterations: usize,
) -> IkReport {
    let n = model.nv();
    let seed = q.clone();
    let lo = model.lower_position_limits();
    let hi = model.upper_position_limits();
    let mut j = DMatrix::zeros(6, n);
    let mut report = IkReport {
        position_error: f64::INFINITY,
        orientation_error: f64::INFINITY,
        iterations: 0,
        converged: false,
    };
    for it in 0..max_iterations {
        frame_jacobian(model, data, q.as_slice(), frame, &mut j);
        let e = pose_error(target, &frame_placement(model, data, frame));
        report.position_error = e.fixed_rows::<3>(0).norm();
        report.orientation_error = e.fixed_rows::<3>(3).norm();
        report.iterations = it;
        if report.position_error < tolerance && report.orientation_error < tolerance {
            report.converged = true;
            return report;
        }
        // Damping grows with the error: large steps far away, Gauss-Newton close to the solution.
        let lambda2 = 1e-6 + 1e-2 * e.norm_squared();
        let jjt: Matrix6<f64> = Matrix6::from_iterator((&j * j.transpose()).iter().copied())
            + Matrix6::identity() * lambda2;
        let Some(inv) = jjt.try_inverse() else {
            break;
        };
        let jpinv = j.transpose() * DMatrix::from_iterator(6, 6, inv.iter().copied());
        let task = &jpinv * DVector::from_iterator(6, e.iter().copied());
        // Null-space pull towards the seed, switched off close to the solution (the damped pseudo-inverse
        // makes the projector inexact, which would otherwise leave a small residual).
        let mut dq = task;
        if e.norm() > 1e-4 {
            let nullspace = DMatrix::identity(n, n) - &jpinv * &j;
            dq += nullspace * (&seed - &*q) * 0.1;
        }
        let norm = dq.norm();
        if norm > 0.3 {
            dq *= 0.3 / norm;
        }
        *q += dq;
        for k in 0..n {
            q[k] = q[k].clamp(lo[k], hi[k]);
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_model::forward_kinematics;

    fn lwr() -> Model {
        Model::from_urdf_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../urdf/lwr4plus.urdf"
        ))
        .unwrap()
    }

    #[test]
    fn reaches_a_pose_of_another_configuration() {
        let m = lwr();
        let mut d = Data::new(&m);
        let ee = m.frame_id("lwr_ee").unwrap();
        let q_goal = [0.4, 0.7, -0.3, -1.2, 0.5, 0.9, -0.2];
        forward_kinematics(&m, &mut d, &q_goal);
        let target = frame_placement(&m, &d, ee);
        let mut q = DVector::from_column_slice(&[0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0]);
        let r = solve_pose(&m, &mut d, ee, &target, &mut q, 1e-10, 2000);
        assert!(r.converged, "{r:?}");
        forward_kinematics(&m, &mut d, q.as_slice());
        let e = pose_error(&target, &frame_placement(&m, &d, ee));
        assert!(e.norm() < 1e-9);
        for k in 0..7 {
            assert!(q[k] >= m.lower_position_limits()[k] && q[k] <= m.upper_position_limits()[k]);
        }
    }

    #[test]
    fn reports_an_unreachable_pose() {
        let m = lwr();
        let mut d = Data::new(&m);
        let ee = m.frame_id("lwr_ee").unwrap();
        let target = Isometry3::translation(3.0, 0.0, 0.5);
        let mut q = DVector::zeros(7);
        let r = solve_pose(&m, &mut d, ee, &target, &mut q, 1e-10, 300);
        assert!(!r.converged);
        assert!(r.position_error > 1.5, "{r:?}");
    }
}

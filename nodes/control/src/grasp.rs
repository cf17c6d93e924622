//! Grasp geometry, eqs. (4)-(9): the twist transformation `G_i(rho)`, the block rotation `R_i(eta)`,
//! the desired end-effector velocity (5), its ideal/error decomposition (6)-(7) and the drift (9)
//! of the end-effector trajectory caused by a biased grasp estimate.
//!
//! # Convention (derived)
//! A point rigidly attached to the object at `rho` (object frame, from the centre of mass) moves with
//! `v_rho = v_obj + omega x rho = v_obj - S(rho) omega`. With `G_i(rho) = [I 0; S(rho) I]` (4),
//! `G_i^T = [I -S(rho); 0 I]`, so `G_i^T (v; omega) = (v + omega x rho; omega)`: `G_i^T` maps the
//! object twist (object frame, at the centre of mass) to the grasp-point twist (object axes), and
//! `G_i` maps a grasp-point wrench `(f; tau)` to the object wrench `(f; tau + rho x f)` (23).
//!
//! `eta_i` is the orientation of the end-effector frame `Sigma_i` in the object frame, i.e. the
//! rotation `R_oi` taking `Sigma_i` coordinates to `Sigma_o` coordinates (the paper lists
//! `eta_1 = (0,0,0,1)`: the front robot's grippers face the object turned by 180 deg about z). The
//! paper's `R(eta)` is "the transformation from `Sigma_o` to `Sigma_i`", which re-expresses an
//! object-frame vector in `Sigma_i`: `R(eta) = R_oi^T`. Hence (5) gives the end-effector **body**
//! twist (expressed in `Sigma_i`): `xdot_i,d = blockdiag(R_oi^T, R_oi^T) G_i^T(rho) xdot_obj,d^o`.
//!
//! With this convention the paper's biased run (`eta_4` rotated by +5 deg about z while the true
//! grasp is the identity) commands `R_z(-5 deg) v_obj`: on the upper loop of the figure eight
//! (object at `y > 0`) the end effector runs `(R_z(-5deg) - I) p ~ 0.087 (p_y, -p_x)`, i.e. on
//! average 2.2 cm too far in `+x`, and the object pushes it back in `-x`, as section IV-B reports.

use crate::so3::{quaternion_propagation_matrix, skew};
use nalgebra::{
    Isometry3, Matrix3, Matrix4x3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector4, Vector6,
};

/// Grasp parameters of one end effector in the object frame: grasp point `rho` (from the object's
/// centre of mass) and end-effector orientation `eta` (`R_oi`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspGeometry {
    pub rho: Vector3<f64>,
    pub eta: UnitQuaternion<f64>,
}

impl GraspGeometry {
    pub fn new(rho: Vector3<f64>, eta: UnitQuaternion<f64>) -> Self {
        GraspGeometry { rho, eta }
    }
    /// From the paper's notation: `rho` in metres and `eta = (w, x, y, z)`.
    pub fn from_paper(rho: [f64; 3], eta_wxyz: [f64; 4]) -> Self {
        let q = nalgebra::Quaternion::new(eta_wxyz[0], eta_wxyz[1], eta_wxyz[2], eta_wxyz[3]);
        GraspGeometry {
            rho: Vector3::from(rho),
            eta: UnitQuaternion::from_quaternion(q),
        }
    }
    /// Pose of the end-effector frame in the object frame.
    pub fn ee_in_object(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.rho), self.eta)
    }
}

/// Twist transformation matrix `G_i(rho) = [I3 0; S(rho) I3]` (4).
pub fn twist_transformation(rho: &Vector3<f64>) -> Matrix6<f64> {
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(rho));
    g
}

/// Inverse of (4): `G_i^{-1}(rho) = [I3 0; -S(rho) I3]` (used by the no-squeeze inverse (25)).
pub fn twist_transformation_inverse(rho: &Vector3<f64>) -> Matrix6<f64> {
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(rho)));
    g
}

/// Block rotation `R_i(eta) = blockdiag(R(eta), R(eta))` with `R(eta) = R_oi^T`, the transformation
/// from `Sigma_o` to `Sigma_i` (text after (4)).
pub fn block_rotation(eta: &UnitQuaternion<f64>) -> Matrix6<f64> {
    block_diag_rot(&eta.to_rotation_matrix().matrix().transpose())
}

/// `blockdiag(r, r)`.
pub fn block_diag_rot(r: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}

/// Velocity map `R_i(eta) G_i^T(rho)` of (5).
pub fn velocity_map(grasp: &GraspGeometry) -> Matrix6<f64> {
    block_rotation(&grasp.eta) * twist_transformation(&grasp.rho).transpose()
}

/// Desired end-effector velocity (5): `xdot_i,d = R_i(eta_hat) G_i^T(rho_hat) xdot_obj,d^o`, the
/// end-effector body twist (in `Sigma_i`) for the object body twist `xdot_obj,d^o`. Computed without
/// forming 6x6 matrices.
#[inline]
pub fn desired_ee_velocity(
    grasp_estimate: &GraspGeometry,
    object_twist: &Vector6<f64>,
) -> Vector6<f64> {
    let v = object_twist.fixed_rows::<3>(0).into_owned();
    let w = object_twist.fixed_rows::<3>(3).into_owned();
    let v_grasp = v + w.cross(&grasp_estimate.rho);
    let rt = grasp_estimate.eta.inverse();
    let vl = rt * v_grasp;
    let wl = rt * w;
    Vector6::new(vl.x, vl.y, vl.z, wl.x, wl.y, wl.z)
}

/// Ideal velocity map `RG_i^* = R_i(eta^*) G_i^T(rho^*)` of (6).
pub fn ideal_velocity_map(grasp_true: &GraspGeometry) -> Matrix6<f64> {
    velocity_map(grasp_true)
}

/// Velocity map error `Delta RG_i` of (6)-(7), built from the three terms
/// `R_i(eta^*) Delta G_i^T + Delta R_i G_i^T(rho^*) + Delta R_i Delta G_i^T`
/// with `Delta R_i = R_i(eta_hat) - R_i(eta^*)` and `Delta G_i = G_i(rho_hat) - G_i(rho^*)`.
/// (The printed (7) repeats the hatted ideal term in its first summand; the expansion above is the one
/// for which `RG^* + Delta RG = R_i(eta_hat) G_i^T(rho_hat)` and (8) holds.)
pub fn velocity_map_error(
    grasp_true: &GraspGeometry,
    grasp_estimate: &GraspGeometry,
) -> Matrix6<f64> {
    let r_star = block_rotation(&grasp_true.eta);
    let g_star_t = twist_transformation(&grasp_true.rho).transpose();
    let delta_r = block_rotation(&grasp_estimate.eta) - r_star;
    let delta_g_t = (twist_transformation(&grasp_estimate.rho)
        - twist_transformation(&grasp_true.rho))
    .transpose();
    r_star * delta_g_t + delta_r * g_star_t + delta_r * delta_g_t
}

/// Transformation `T(x) = [I3 0; 0 Q(x)]` of (9): maps the end-effector body twist to the derivative of
/// (position, quaternion (w,x,y,z)) when the linear part is already expressed in the integration frame.
/// Returns `(p_dot, q_dot)`.
pub fn pose_rate(
    orientation: &UnitQuaternion<f64>,
    twist: &Vector6<f64>,
) -> (Vector3<f64>, Vector4<f64>) {
    let q: Matrix4x3<f64> = quaternion_propagation_matrix(orientation);
    (
        twist.fixed_rows::<3>(0).into_owned(),
        q * twist.fixed_rows::<3>(3),
    )
}

/// Integrator of the end-effector trajectory drift (9): the ideal trajectory `x_i,d^*` (true grasp) and
/// the commanded one `x_i,d` (estimated grasp) both start at the true end-effector pose and are driven by
/// the same object body twist through (5). The end-effector body twist is mapped to the pose derivative
/// with `T(x)` (quaternion propagation) and integrated exactly for a constant twist over each step.
#[derive(Debug, Clone)]
pub struct GraspDrift {
    pub grasp_true: GraspGeometry,
    pub grasp_estimate: GraspGeometry,
    /// `x_i,d^*(t)`: ideal (object-compatible) end-effector pose in the integration frame.
    pub ideal: Isometry3<f64>,
    /// `x_i,d(t)`: commanded end-effector pose.
    pub commanded: Isometry3<f64>,
}

impl GraspDrift {
    /// `ee_pose0` is the end-effector pose at t = 0 in the frame where the trajectory is recorded
    /// (arm base, world, ...).
    pub fn new(
        grasp_true: GraspGeometry,
        grasp_estimate: GraspGeometry,
        ee_pose0: Isometry3<f64>,
    ) -> Self {
        GraspDrift {
            grasp_true,
            grasp_estimate,
            ideal: ee_pose0,
            commanded: ee_pose0,
        }
    }

    /// Advance by `dt` with the object body twist `xdot_obj,d^o` held constant over the step.
    pub fn step(&mut self, object_twist: &Vector6<f64>, dt: f64) {
        let t_star = desired_ee_velocity(&self.grasp_true, object_twist);
        let t_hat = desired_ee_velocity(&self.grasp_estimate, object_twist);
        integrate_body_twist(&mut self.ideal, &t_star, dt);
        integrate_body_twist(&mut self.commanded, &t_hat, dt);
    }

    /// `Delta x_i(t)` of (9): position difference and orientation difference (rotation vector of
    /// `R_cmd R_ideal^T`, integration frame), stacked `(linear; angular)`.
    pub fn drift(&self) -> Vector6<f64> {
        let dp = self.commanded.translation.vector - self.ideal.translation.vector;
        let dr = (self.commanded.rotation * self.ideal.rotation.inverse()).scaled_axis();
        Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
    }
}

/// Integrate a pose by a body twist held constant over `dt` (rotation exact, position with the
/// mid-step rotation: exact for pure translation, second-order otherwise).
pub fn integrate_body_twist(pose: &mut Isometry3<f64>, body_twist: &Vector6<f64>, dt: f64) {
    let v = body_twist.fixed_rows::<3>(0).into_owned();
    let w = body_twist.fixed_rows::<3>(3).into_owned();
    let r0 = pose.rotation;
    let r_mid = r0 * UnitQuaternion::from_scaled_axis(w * (0.5 * dt));
    pose.translation.vector += r_mid * v * dt;
    pose.rotation = r0 * UnitQuaternion::from_scaled_axis(w * dt);
    pose.rotation.renormalize_fast();
}

/// Integrate a pose by a space (base-axes) twist referenced at the pose origin, constant over `dt`.
pub fn integrate_space_twist(pose: &mut Isometry3<f64>, twist: &Vector6<f64>, dt: f64) {
    let v = twist.fixed_rows::<3>(0).into_owned();
    let w = twist.fixed_rows::<3>(3).into_owned();
    pose.translation.vector += v * dt;
    pose.rotation = UnitQuaternion::from_scaled_axis(w * dt) * pose.rotation;
    pose.rotation.renormalize_fast();
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v3() -> impl Strategy<Value = Vector3<f64>> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(a, b, c)| Vector3::new(a, b, c))
    }
    fn quat() -> impl Strategy<Value = UnitQuaternion<f64>> {
        (-3.0..3.0f64, -1.5..1.5f64, -3.0..3.0f64)
            .prop_map(|(a, b, c)| UnitQuaternion::from_euler_angles(a, b, c))
    }

    #[test]
    fn g_transpose_gives_grasp_point_velocity() {
        let rho = Vector3::new(0.39, -0.24, 0.1);
        let v = Vector3::new(0.1, 0.2, -0.3);
        let w = Vector3::new(0.5, -0.4, 0.9);
        let t = twist_transformation(&rho).transpose() * Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let vp = v + w.cross(&rho);
        assert!((t.fixed_rows::<3>(0) - vp).norm() < 1e-15);
        assert!((t.fixed_rows::<3>(3) - w).norm() < 1e-15);
    }

    #[test]
    fn g_maps_wrench_to_com() {
        let rho = Vector3::new(0.39, 0.24, 0.0);
        let f = Vector3::new(0.0, 0.0, 10.0);
        let h = twist_transformation(&rho) * Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
        assert!((h.fixed_rows::<3>(3) - rho.cross(&f)).norm() < 1e-15);
        assert!(
            (twist_transformation(&rho) * twist_transformation_inverse(&rho) - Matrix6::identity())
                .norm()
                < 1e-15
        );
    }

    #[test]
    fn paper_grasp_180_deg_flips_xy() {
        // eta_1 = (0,0,0,1): gripper 1 faces the object turned by 180 deg about z.
        let g = GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]);
        let x = desired_ee_velocity(&g, &Vector6::new(0.05, 0.02, 0.01, 0.0, 0.0, 0.0));
        assert!((x - Vector6::new(-0.05, -0.02, 0.01, 0.0, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn bias_of_5_deg_rotates_velocity_by_minus_5_deg() {
        let est = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [0.999, 0.0, 0.0, 0.0436]);
        let x = desired_ee_velocity(&est, &Vector6::new(0.0, 0.078, 0.0, 0.0, 0.0, 0.0));
        let ang = 5.0f64.to_radians();
        // R_z(-5 deg) (0, v) = (v sin 5deg, v cos 5deg)
        assert!((x[0] - 0.078 * ang.sin()).abs() < 1e-5, "{x}");
        assert!((x[1] - 0.078 * ang.cos()).abs() < 1e-5);
    }

    /// (9) with the quaternion propagation formula `q_dot = Q(q) omega` integrated by RK4 (position with
    /// `p_dot = R(q) v_body`) agrees with `GraspDrift`'s exponential-map integration, for a rotating and
    /// translating object and a grasp biased in both position and orientation.
    #[test]
    fn drift_matches_rk4_of_quaternion_propagation() {
        let truth = GraspGeometry::from_paper([0.39, -0.24, 0.05], [0.0, 0.0, 0.0, 1.0]);
        let est = GraspGeometry::new(
            Vector3::new(0.40, -0.22, 0.05),
            UnitQuaternion::from_euler_angles(0.02, -0.03, std::f64::consts::PI + 0.05),
        );
        let x0 = Isometry3::from_parts(
            Vector3::new(0.5, 0.1, 0.9).into(),
            UnitQuaternion::from_euler_angles(0.3, 0.1, -0.4),
        );
        let mut d = GraspDrift::new(truth, est, x0);
        let twist = |t: f64| {
            Vector6::new(
                0.05 * t.cos(),
                0.03,
                -0.02 * t.sin(),
                0.1 * t.sin(),
                -0.05,
                0.08,
            )
        };
        // RK4 on (p, q) for the commanded trajectory
        let f = |p_q: &(Vector3<f64>, nalgebra::Vector4<f64>), t: f64| {
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                p_q.1[0], p_q.1[1], p_q.1[2], p_q.1[3],
            ));
            let tb = desired_ee_velocity(&est, &twist(t));
            let (_, qd) = pose_rate(&q, &tb);
            (q * tb.fixed_rows::<3>(0).into_owned(), qd)
        };
        let q0 = x0.rotation;
        let mut y = (
            x0.translation.vector,
            nalgebra::Vector4::new(q0.w, q0.i, q0.j, q0.k),
        );
        let h = 0.001;
        for k in 0..5000 {
            let t = k as f64 * h;
            let add = |a: &(Vector3<f64>, nalgebra::Vector4<f64>),
                       b: &(Vector3<f64>, nalgebra::Vector4<f64>),
                       s: f64| (a.0 + b.0 * s, a.1 + b.1 * s);
            let k1 = f(&y, t);
            let k2 = f(&add(&y, &k1, h / 2.0), t + h / 2.0);
            let k3 = f(&add(&y, &k2, h / 2.0), t + h / 2.0);
            let k4 = f(&add(&y, &k3, h), t + h);
            y.0 += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0);
            y.1 += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0);
            d.step(&twist(t + h / 2.0), h);
        }
        let q_rk = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            y.1[0], y.1[1], y.1[2], y.1[3],
        ));
        assert!(
            (d.commanded.translation.vector - y.0).norm() < 1e-6,
            "{} vs {}",
            d.commanded.translation.vector,
            y.0
        );
        assert!(d.commanded.rotation.angle_to(&q_rk) < 1e-6);
        // and the drift is not trivially zero
        assert!(d.drift().norm() > 1e-3);
    }

    proptest! {
        #[test]
        fn fast_map_equals_matrix_form(rho in v3(), eta in quat(), v in v3(), w in v3()) {
            let g = GraspGeometry::new(rho, eta);
            let xo = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
            let a = desired_ee_velocity(&g, &xo);
            let b = velocity_map(&g) * xo;
            prop_assert!((a - b).norm() < 1e-12);
        }

        #[test]
        fn decomposition_6_7_is_exact(r1 in v3(), e1 in quat(), r2 in v3(), e2 in quat(), v in v3(), w in v3()) {
            let gt = GraspGeometry::new(r1, e1);
            let ge = GraspGeometry::new(r2, e2);
            let xo = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
            let lhs = desired_ee_velocity(&ge, &xo);
            let rhs = ideal_velocity_map(&gt) * xo + velocity_map_error(&gt, &ge) * xo;
            prop_assert!((lhs - rhs).norm() < 1e-12);
            // (8): identical estimate -> no error term
            prop_assert!(velocity_map_error(&gt, &gt).norm() < 1e-15);
        }
    }
}

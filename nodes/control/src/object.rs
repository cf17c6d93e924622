//! Object model, eqs. (2)-(3) and (23)-(25): object dynamics, the grasp matrix `G`, its no-squeeze
//! pseudo-inverse `G^dagger`, and the gravity-compensation wrench `f_i,g` of section III-A.
//!
//! [`GraspMatrix`] is the fixed-size (const `N`) view of a team's grasp matrix, stacked wrenches
//! `[Vector6; N]`; its maths is that of [`crate::team`] (slices, any number of arms), which it calls.
//!
//! # Wrench sign (derived)
//! The statics of the object (2)-(3) at rest read `G f = -m_o g` with `g = (0, 0, -9.81)`: the wrenches
//! `f_i` the grippers apply **to the object** hold it up. A wrist sensor measures the reaction, the
//! load the object puts **on the gripper**, `h_i = -f_i`; the impedance (28) must yield in the direction
//! of `h_i` (a push on the gripper moves it away). The paper's compensation term
//! `f_i,g = G^dagger (-m_o g; 0)` (section III-A, on-object convention) is the load
//! `h_i,g = -f_i,g = G^dagger (m_o g; 0)` on the gripper; (28) is driven by
//! `Delta f_i = h_i - h_i,g` (equivalently `-(f_i - f_i,g)`). Both are provided.

use crate::grasp::{twist_transformation, twist_transformation_inverse, GraspGeometry};
use crate::so3::skew;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Grasp matrix `G = [G_1 ... G_N]` (23) for `N` grasp points (object frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspMatrix<const N: usize> {
    pub rho: [Vector3<f64>; N],
}

impl<const N: usize> GraspMatrix<N> {
    /// From the grasp points `rho_i` (object frame, from the centre of mass).
    pub fn new(rho: [Vector3<f64>; N]) -> Self {
        GraspMatrix { rho }
    }
    pub fn from_grasps(grasps: &[GraspGeometry; N]) -> Self {
        GraspMatrix {
            rho: core::array::from_fn(|i| grasps[i].rho),
        }
    }
    /// Block `G_i` (4).
    pub fn block(&self, i: usize) -> Matrix6<f64> {
        twist_transformation(&self.rho[i])
    }
    /// Net object wrench (23): `f_obj^o = G f^o = sum_i G_i f_i^o` ([`crate::team::object_wrench`]).
    pub fn object_wrench(&self, f: &[Vector6<f64>; N]) -> Vector6<f64> {
        crate::team::object_wrench(&self.rho, f)
    }
    /// No-squeeze pseudo-inverse (25) applied to an object wrench: `G^dagger f_obj`, i.e. arm `i`
    /// gets `(1/N) G_i^{-1} f_obj = (1/N) (f; tau - rho_i x f)` ([`crate::team::no_squeeze_share`]).
    pub fn distribute(&self, f_obj: &Vector6<f64>) -> [Vector6<f64>; N] {
        core::array::from_fn(|i| crate::team::no_squeeze_share(N, &self.rho[i], f_obj))
    }
    /// Internal part (24) `(I - G^dagger G) f` of the stacked wrenches ([`crate::team::internal_wrench`]).
    pub fn internal_wrench(&self, f: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let mut out = [Vector6::zeros(); N];
        // the sizes match by construction; an empty team has nothing to split
        let _ = crate::team::internal_wrench(&self.rho, f, &mut out);
        out
    }
    /// External part (26) `G^dagger G f` of the stacked wrenches ([`crate::team::external_wrench`]).
    pub fn external_wrench(&self, f: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let mut out = [Vector6::zeros(); N];
        let _ = crate::team::external_wrench(&self.rho, f, &mut out);
        out
    }
    /// Block `i` (6x6) of the no-squeeze pseudo-inverse (25): `(1/N) [I 0; S(rho_i) I]^T^T = (1/N) G_i^{-1}`.
    pub fn pseudo_inverse_block(&self, i: usize) -> Matrix6<f64> {
        twist_transformation_inverse(&self.rho[i]) / N as f64
    }
    /// Dense `6 x 6N` grasp matrix (allocates; for analysis and tests, not the control cycle).
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut g = nalgebra::DMatrix::zeros(6, 6 * N);
        for i in 0..N {
            g.view_mut((0, 6 * i), (6, 6)).copy_from(&self.block(i));
        }
        g
    }
    /// Dense `6N x 6` no-squeeze pseudo-inverse (25), printed form
    /// `(1/N) [I S(rho_1) ... I S(rho_N); 0 I ... 0 I]^T` (allocates).
    pub fn pseudo_inverse_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut top = nalgebra::DMatrix::zeros(6, 6 * N);
        for i in 0..N {
            let mut b = Matrix6::identity();
            b.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&skew(&self.rho[i]));
            top.view_mut((0, 6 * i), (6, 6)).copy_from(&b);
        }
        top.transpose() / N as f64
    }
}

/// Gravity-compensation load `h_i,g` on gripper `i` (section III-A), object axes, at the grasp point:
/// the share `G^dagger (m_o g; 0)` of the object's weight, `g` the gravity vector in the object frame
/// (e.g. `(0,0,-9.81)` for a level object). `n_arms` is `N` of (25); only this arm's `rho_i` is needed,
/// so each arm computes its own share (distributed scheme).
pub fn gravity_compensation_wrench(
    n_arms: usize,
    object_mass: f64,
    gravity_object: &Vector3<f64>,
    rho: &Vector3<f64>,
) -> Vector6<f64> {
    let n = n_arms.max(1) as f64;
    let f = gravity_object * (object_mass / n);
    let t = -rho.cross(&f);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// The paper's on-object form `f_i,g = G^dagger (-m_o g; 0)`: the wrench gripper `i` must apply to the
/// object to hold it (equal to `-gravity_compensation_wrench`).
pub fn gravity_support_wrench(
    n_arms: usize,
    object_mass: f64,
    gravity_object: &Vector3<f64>,
    rho: &Vector3<f64>,
) -> Vector6<f64> {
    -gravity_compensation_wrench(n_arms, object_mass, gravity_object, rho)
}

/// Object inertia matrix `M_o^o = blockdiag(m_o I3, J_o)` (3).
pub fn object_inertia(object_mass: f64, inertia: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * object_mass));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia);
    m
}

/// Gravity and Coriolis term `C_o^o = (-m_o g^o; omega x J_o omega)` of (3), object frame.
pub fn object_bias(
    object_mass: f64,
    inertia: &Matrix3<f64>,
    gravity_object: &Vector3<f64>,
    omega: &Vector3<f64>,
) -> Vector6<f64> {
    let f = -gravity_object * object_mass;
    let t = omega.cross(&(inertia * omega));
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// Object acceleration from (2): `xddot_obj^o = (M_o^o)^{-1} (f_obj^o - C_o^o)`.
pub fn object_acceleration(
    object_mass: f64,
    inertia: &Matrix3<f64>,
    gravity_object: &Vector3<f64>,
    omega: &Vector3<f64>,
    f_obj: &Vector6<f64>,
) -> Option<Vector6<f64>> {
    let rhs = f_obj - object_bias(object_mass, inertia, gravity_object, omega);
    let lin = rhs.fixed_rows::<3>(0) / object_mass;
    let ang = inertia
        .cholesky()?
        .solve(&rhs.fixed_rows::<3>(3).into_owned());
    Some(Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    pub(crate) fn paper_grasp() -> GraspMatrix<4> {
        GraspMatrix::new([
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ])
    }

    #[test]
    fn g_gdagger_is_identity_dense() {
        let g = paper_grasp();
        let p = g.to_dense() * g.pseudo_inverse_dense();
        assert!((p - DMatrix::<f64>::identity(6, 6)).norm() < 1e-14);
        // blocks agree with the printed form
        let pd = g.pseudo_inverse_dense();
        for i in 0..4 {
            assert!((pd.view((6 * i, 0), (6, 6)) - g.pseudo_inverse_block(i)).norm() < 1e-15);
        }
    }

    #[test]
    fn weight_is_shared_and_balanced() {
        let g = paper_grasp();
        let gr = Vector3::new(0.0, 0.0, -9.81);
        let loads: [Vector6<f64>; 4] =
            core::array::from_fn(|i| gravity_compensation_wrench(4, 3.2, &gr, &g.rho[i]));
        // the loads on the grippers add up to the weight, with no net torque about the centre of mass
        let total = g.object_wrench(&loads);
        assert!((total - Vector6::new(0.0, 0.0, -3.2 * 9.81, 0.0, 0.0, 0.0)).norm() < 1e-12);
        // support wrenches hold the object: G f = -m g, and object_acceleration is zero
        let sup: [Vector6<f64>; 4] =
            core::array::from_fn(|i| gravity_support_wrench(4, 3.2, &gr, &g.rho[i]));
        let f_obj = g.object_wrench(&sup);
        let a =
            object_acceleration(3.2, &Matrix3::identity(), &gr, &Vector3::zeros(), &f_obj).unwrap();
        assert!(a.norm() < 1e-12);
        assert!((loads[0][2] + 3.2 * 9.81 / 4.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn g_distribute_roundtrip(r in proptest::array::uniform3(proptest::array::uniform3(-1.0..1.0f64)),
                                  f in proptest::array::uniform6(-50.0..50.0f64)) {
            let g = GraspMatrix::new(r.map(Vector3::from));
            let fo = Vector6::from(f);
            let parts = g.distribute(&fo);
            prop_assert!((g.object_wrench(&parts) - fo).norm() < 1e-10);
        }
    }
}

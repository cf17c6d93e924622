//! Load distribution: weighted pseudo-inverses of the grasp matrix `G` (23), (25) and per-arm
//! capacity shares (issue 9, beyond the paper).
//!
//! # Weighted pseudo-inverse (derived)
//! For per-arm symmetric positive semi-definite weights `W_i` (6x6, object axes, at the grasp point)
//! the weighted pseudo-inverse
//! `G^+_W = W G^T (G W G^T)^-1`, `W = blockdiag(W_1 .. W_N)`, block `B_i = W_i G_i^T (sum_j G_j W_j G_j^T)^-1`,
//! is the right inverse (`G G^+_W = I`) whose distribution `f = G^+_W f_obj` minimises
//! `sum_i f_i^T W_i^-1 f_i` under `G f = f_obj` (Lagrange: `W^-1 f = G^T lambda`). It splits any stacked
//! wrench into an external part `G^+_W G f` (moves the object, (26)) and an internal part
//! `(I - G^+_W G) f` (null space of `G`, (24)); the split depends on the metric. Two metrics matter:
//!
//! - **Capacity shares** `c_i >= 0`, `sum c_i = 1`: `W_i = c_i G_i^-1 G_i^-T`. Then `G W G^T = sum c_i I = I`
//!   and `B_i = c_i G_i^-1`: arm `i` carries the share `c_i` of the object wrench, carried to its grasp
//!   point, `f_i = c_i (f; tau - rho_i x f)`. Equal shares `c_i = 1/N` give exactly the paper's
//!   no-squeeze `G^dagger` (25) ([`crate::object::GraspMatrix::distribute`]).
//! - **Stiffness** `W_i = K_i^o` (the arm impedance stiffness in object axes): a rigid object displaced
//!   by `delta x_o` loads the arms with `f = K G^T delta x_o = K G^T (G K G^T)^-1 f_obj = G^+_K f_obj`.
//!   Every wrench an external push (or the object's weight) produces through the impedances is external
//!   in this metric: its internal part is exactly zero. This is the metric of the internal-force
//!   feedback ([`crate::internal_force_feedback`]); with it the feedback leaves the object impedance (27)
//!   unchanged. (With the paper's `G^dagger` a pure object torque, which the arms take mostly as
//!   grasp-point forces, would have an internal part.)
//!
//! # Load distribution and its internal target
//! [`LoadDistribution`] holds the capacity shares. Its desired wrench `h_i,d = c_i G_i^-1 (m_o g; 0)` is
//! the load on gripper `i` that its gravity compensation removes (generalising
//! [`crate::object::gravity_compensation_wrench`], which is the equal-share case; same sign convention:
//! load on the gripper). The internal part of the desired distribution in the stiffness metric,
//! `h_int,d = (I - G^+_K G) h_d = h_d - G^+_K f_obj`, is the target of the internal-force feedback: the
//! feedback then regulates to the distribution, not to zero (which would restore the stiffness-weighted
//! sharing and erase the shares).
//!
//! Everything is computed once at configuration (`new`); the per-step functions are a few fixed-size
//! 6x6 products and allocate nothing.

use crate::errors::ControlError;
use crate::object::GraspMatrix;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Weighted pseudo-inverse `G^+_W = W G^T (G W G^T)^-1` of the grasp matrix (23), stored as its `N`
/// blocks `B_i` (6x6); see the module doc for the metrics. The fixed-size view of
/// [`crate::team::weighted_inverse_blocks`] (and of [`crate::team::TeamModel::weighted`] for a team
/// sized at run time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedPseudoInverse<const N: usize> {
    pub grasp: GraspMatrix<N>,
    blocks: [Matrix6<f64>; N],
}

impl<const N: usize> WeightedPseudoInverse<N> {
    /// From per-arm weights `W_i` (symmetric positive semi-definite, object axes, at the grasp point;
    /// a larger weight takes a larger part). Refuses a non-symmetric/indefinite weight, or weights for
    /// which `G W G^T` is singular (the arms together cannot hold the object in some direction).
    pub fn new(grasp: GraspMatrix<N>, weights: &[Matrix6<f64>; N]) -> Result<Self, ControlError> {
        let mut blocks = [Matrix6::zeros(); N];
        crate::team::weighted_inverse_blocks(&grasp.rho, weights, &mut blocks)?;
        Ok(WeightedPseudoInverse { grasp, blocks })
    }

    /// Capacity-share metric `W_i = c_i G_i^-1 G_i^-T` (module doc): `B_i = c_i G_i^-1`. The shares
    /// are normalised to sum 1; each must be finite and `>= 0`, at least one `> 0`.
    pub fn from_shares(grasp: GraspMatrix<N>, shares: &[f64; N]) -> Result<Self, ControlError> {
        let c = normalised_shares(shares)?;
        let w: [Matrix6<f64>; N] =
            core::array::from_fn(|i| crate::team::share_weight(c[i], &grasp.rho[i]));
        Self::new(grasp, &w)
    }

    /// Stiffness metric `W_i = K_i^o` (arm stiffness in object axes, at the grasp point): the metric in
    /// which every wrench a rigid object displacement produces is external (module doc).
    pub fn from_stiffness(
        grasp: GraspMatrix<N>,
        stiffness_object: &[Matrix6<f64>; N],
    ) -> Result<Self, ControlError> {
        Self::new(grasp, stiffness_object)
    }

    /// Block `B_i` (6x6) of `G^+_W`.
    pub fn block(&self, i: usize) -> &Matrix6<f64> {
        &self.blocks[i]
    }

    /// Part of the object wrench `f_obj` taken by arm `i`: `B_i f_obj`.
    #[inline]
    pub fn share(&self, i: usize, f_obj: &Vector6<f64>) -> Vector6<f64> {
        self.blocks[i] * f_obj
    }

    /// `G^+_W f_obj` for all arms.
    #[inline]
    pub fn distribute(&self, f_obj: &Vector6<f64>) -> [Vector6<f64>; N] {
        core::array::from_fn(|i| self.blocks[i] * f_obj)
    }

    /// External part `G^+_W G f` (26) of the stacked wrenches.
    #[inline]
    pub fn external(&self, f: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        self.distribute(&self.grasp.object_wrench(f))
    }

    /// Internal part `(I - G^+_W G) f` (24) of the stacked wrenches.
    #[inline]
    pub fn internal(&self, f: &[Vector6<f64>; N]) -> [Vector6<f64>; N] {
        let w = self.grasp.object_wrench(f);
        core::array::from_fn(|i| f[i] - self.blocks[i] * w)
    }

    /// Internal part of arm `i` alone from its own wrench `f_i` and the net object wrench
    /// `f_obj = G f` (23): `f_i - B_i f_obj`. This is all an arm needs from the team: one 6-vector.
    #[inline]
    pub fn internal_of(&self, i: usize, f_i: &Vector6<f64>, f_obj: &Vector6<f64>) -> Vector6<f64> {
        f_i - self.blocks[i] * f_obj
    }
}

/// Validate capacity shares and normalise them to sum 1.
pub fn normalised_shares<const N: usize>(shares: &[f64; N]) -> Result<[f64; N], ControlError> {
    let mut c = [0.0; N];
    crate::team::normalised_shares(shares, &mut c)?;
    Ok(c)
}

/// Per-arm capacity shares of the object load (module doc): the desired wrench of each arm and the
/// internal part of that distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadDistribution<const N: usize> {
    /// Normalised shares `c_i` (sum 1).
    pub shares: [f64; N],
    /// The share-weighted pseudo-inverse, `B_i = c_i G_i^-1`.
    pub inverse: WeightedPseudoInverse<N>,
}

impl<const N: usize> LoadDistribution<N> {
    /// Shares `capacities` (normalised; e.g. `[0.3, 0.2, 0.2, 0.3]`).
    pub fn new(grasp: GraspMatrix<N>, capacities: &[f64; N]) -> Result<Self, ControlError> {
        let shares = normalised_shares(capacities)?;
        Ok(LoadDistribution {
            shares,
            inverse: WeightedPseudoInverse::from_shares(grasp, &shares)?,
        })
    }

    /// Equal shares: the paper's `G^dagger` (25).
    pub fn equal(grasp: GraspMatrix<N>) -> Result<Self, ControlError> {
        Self::new(grasp, &[1.0; N])
    }

    /// Desired wrench of arm `i` for the object wrench `f_obj` (object axes, at the grasp point):
    /// `c_i G_i^-1 f_obj = c_i (f; tau - rho_i x f)`.
    #[inline]
    pub fn desired_wrench(&self, i: usize, f_obj: &Vector6<f64>) -> Vector6<f64> {
        share_wrench(self.shares[i], &self.inverse.grasp.rho[i], f_obj)
    }

    /// Desired wrenches of all arms.
    pub fn desired_wrenches(&self, f_obj: &Vector6<f64>) -> [Vector6<f64>; N] {
        core::array::from_fn(|i| self.desired_wrench(i, f_obj))
    }

    /// Gravity-compensation load `h_i,g = c_i G_i^-1 (m_o g; 0)` on gripper `i` (object axes, at the
    /// grasp point; `gravity_object` is `g` in the object frame). Equal shares give
    /// [`crate::object::gravity_compensation_wrench`].
    #[inline]
    pub fn gravity_load(
        &self,
        i: usize,
        object_mass: f64,
        gravity_object: &Vector3<f64>,
    ) -> Vector6<f64> {
        gravity_load_share(
            self.shares[i],
            &self.inverse.grasp.rho[i],
            object_mass,
            gravity_object,
        )
    }

    /// Internal part, in the metric of `split` (normally the stiffness metric), of the desired
    /// distribution of `f_obj`: `h_int,d = h_d - B^split f_obj`, the feedback target of every arm.
    pub fn internal_target(
        &self,
        split: &WeightedPseudoInverse<N>,
        f_obj: &Vector6<f64>,
    ) -> [Vector6<f64>; N] {
        core::array::from_fn(|i| self.internal_target_of(i, split, f_obj))
    }

    /// [`Self::internal_target`] for arm `i` only.
    #[inline]
    pub fn internal_target_of(
        &self,
        i: usize,
        split: &WeightedPseudoInverse<N>,
        f_obj: &Vector6<f64>,
    ) -> Vector6<f64> {
        self.desired_wrench(i, f_obj) - split.share(i, f_obj)
    }
}

/// One arm's share `c_i G_i^-1 f_obj` (distributed form: only this arm's `c_i`, `rho_i` are needed).
#[inline]
pub fn share_wrench(share: f64, rho: &Vector3<f64>, f_obj: &Vector6<f64>) -> Vector6<f64> {
    let f = f_obj.fixed_rows::<3>(0).into_owned();
    let t = f_obj.fixed_rows::<3>(3).into_owned() - rho.cross(&f);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z) * share
}

/// One arm's gravity-compensation load `c_i G_i^-1 (m_o g; 0)` (load on the gripper).
#[inline]
pub fn gravity_load_share(
    share: f64,
    rho: &Vector3<f64>,
    object_mass: f64,
    gravity_object: &Vector3<f64>,
) -> Vector6<f64> {
    let w = gravity_object * object_mass;
    share_wrench(share, rho, &Vector6::new(w.x, w.y, w.z, 0.0, 0.0, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impedance::ImpedanceGains;
    use crate::object::gravity_compensation_wrench;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    fn paper_grasp() -> GraspMatrix<4> {
        GraspMatrix::new([
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ])
    }

    #[test]
    fn shares_carry_30_20_20_30_newton() {
        let ld = LoadDistribution::new(paper_grasp(), &[0.3, 0.2, 0.2, 0.3]).unwrap();
        // 100 N load (on the grippers, downwards)
        let w = Vector6::new(0.0, 0.0, -100.0, 0.0, 0.0, 0.0);
        let h = ld.desired_wrenches(&w);
        let expect = [30.0, 20.0, 20.0, 30.0];
        for i in 0..4 {
            assert!((h[i][2] + expect[i]).abs() < 1e-12, "arm {i}: {}", h[i]);
            assert!(h[i][0].abs() < 1e-15 && h[i][1].abs() < 1e-15);
        }
        // they add up to the load, no net torque
        assert!((ld.inverse.grasp.object_wrench(&h) - w).norm() < 1e-12);
        // a 10.19 kg object in gravity: the same 30/20/20/30 N
        let g = Vector3::new(0.0, 0.0, -9.81);
        let m = 100.0 / 9.81;
        for i in 0..4 {
            assert!((ld.gravity_load(i, m, &g) - h[i]).norm() < 1e-12);
        }
        // capacities need not be normalised
        let ld2 = LoadDistribution::new(paper_grasp(), &[3.0, 2.0, 2.0, 3.0]).unwrap();
        assert_eq!(ld2.shares, ld.shares);
    }

    #[test]
    fn equal_shares_are_the_papers_g_dagger() {
        let g = paper_grasp();
        let ld = LoadDistribution::equal(g).unwrap();
        let pd = g.pseudo_inverse_dense();
        for i in 0..4 {
            let b = ld.inverse.block(i);
            let printed = pd.view((6 * i, 0), (6, 6));
            assert!((b - printed).norm() < 1e-12, "block {i}");
            assert!((b - g.pseudo_inverse_block(i)).norm() < 1e-12);
        }
        let w = Vector6::new(3.0, -2.0, 31.4, 0.5, -1.0, 2.0);
        let a = ld.desired_wrenches(&w);
        let b = g.distribute(&w);
        let gr = Vector3::new(0.1, 0.2, -9.81);
        for i in 0..4 {
            assert!((a[i] - b[i]).norm() < 1e-12);
            assert!(
                (ld.gravity_load(i, 3.2, &gr)
                    - gravity_compensation_wrench(4, 3.2, &gr, &g.rho[i]))
                .norm()
                    < 1e-12
            );
        }
    }

    #[test]
    fn stiffness_metric_matches_the_dense_formula_and_rigid_displacement() {
        let g = paper_grasp();
        let k = [ImpedanceGains::paper().k; 4];
        let p = WeightedPseudoInverse::from_stiffness(g, &k).unwrap();
        // dense K G^T (G K G^T)^-1 (independent formula)
        let gd = g.to_dense();
        let mut kd = DMatrix::<f64>::zeros(24, 24);
        for i in 0..4 {
            kd.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&k[i]);
        }
        let gkgt = &gd * &kd * gd.transpose();
        let dense = &kd * gd.transpose() * gkgt.try_inverse().unwrap();
        for i in 0..4 {
            assert!((p.block(i) - dense.view((6 * i, 0), (6, 6))).norm() < 1e-10);
        }
        // a rigid object displacement loads the arms with K G^T dx: purely external in this metric
        let dx = Vector6::new(0.01, -0.02, 0.005, 0.02, -0.01, 0.05);
        let f: [Vector6<f64>; 4] = core::array::from_fn(|i| k[i] * g.block(i).transpose() * dx);
        for x in p.internal(&f) {
            assert!(x.norm() < 1e-10, "{x}");
        }
        // ... but not in the paper's metric (a torque about z taken by grasp-point forces)
        let paper = g.internal_wrench(&f);
        assert!(paper.iter().map(|x| x.norm()).fold(0.0, f64::max) > 0.1);
    }

    #[test]
    fn refuses_bad_shares_and_weights() {
        let g = paper_grasp();
        let e = LoadDistribution::new(g, &[0.3, -0.2, 0.2, 0.3]).unwrap_err();
        assert!(e.to_string().contains("load_share[1]"), "{e}");
        assert!(LoadDistribution::new(g, &[0.0; 4]).is_err());
        assert!(LoadDistribution::new(g, &[f64::NAN, 1.0, 1.0, 1.0]).is_err());
        // a single arm with a pure-force weight cannot take a torque: singular
        let mut w = [Matrix6::zeros(); 4];
        w[0] = Matrix6::from_diagonal(&Vector6::new(1.0, 1.0, 1.0, 0.0, 0.0, 0.0));
        let e = WeightedPseudoInverse::new(g, &w).unwrap_err();
        assert!(matches!(e, ControlError::SingularGrasp { .. }), "{e}");
        let mut bad = [Matrix6::identity(); 4];
        bad[2][(0, 1)] = 1.0;
        assert!(WeightedPseudoInverse::new(g, &bad)
            .unwrap_err()
            .to_string()
            .contains("weight[2]"));
    }

    proptest! {
        #[test]
        fn weighted_inverse_is_a_right_inverse_and_projector(
            r in proptest::array::uniform4(proptest::array::uniform3(-0.6..0.6f64)),
            c in proptest::array::uniform4(0.05..1.0f64),
            f in proptest::array::uniform4(proptest::array::uniform6(-30.0..30.0f64)),
        ) {
            let g = GraspMatrix::new(r.map(Vector3::from));
            let f = f.map(Vector6::from);
            for p in [
                WeightedPseudoInverse::from_shares(g, &c).unwrap(),
                WeightedPseudoInverse::from_stiffness(g, &c.map(|x| ImpedanceGains::block_isotropic(1.0, 1.0, 1.0, 1.0, 200.0 * x, 10.0 / x).k)).unwrap(),
            ] {
                let w = g.object_wrench(&f);
                // G G^+ = I
                prop_assert!((g.object_wrench(&p.distribute(&w)) - w).norm() < 1e-8 * (1.0 + w.norm()));
                let int = p.internal(&f);
                let ext = p.external(&f);
                prop_assert!(g.object_wrench(&int).norm() < 1e-8 * (1.0 + w.norm()));
                let ext2 = p.external(&ext);
                for i in 0..4 {
                    prop_assert!((int[i] + ext[i] - f[i]).norm() < 1e-9);
                    prop_assert!((ext2[i] - ext[i]).norm() < 1e-8 * (1.0 + w.norm()));
                    prop_assert!((p.internal_of(i, &f[i], &w) - int[i]).norm() < 1e-12);
                }
            }
        }
    }
}

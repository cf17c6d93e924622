//! Team wrench maths for any number of arms, eqs. (23)-(26): the grasp matrix `G` (23), the
//! no-squeeze pseudo-inverse `G^dagger` (25), the internal / external split (24) / (26), weighted
//! right inverses of `G` (load shares, stiffness metric; see [`crate::load_distribution`]), and the
//! map of a wrist-sensor reading into the object frame (the `f_i^o` of (23)).
//!
//! This is the one implementation of these equations in the workspace: the const-generic
//! [`crate::object::GraspMatrix`] and [`crate::load_distribution::WeightedPseudoInverse`] call the
//! slice functions here, and every node (arm, internal wrench, sim bridge, analysis) uses them for a
//! team whose size is known at run time only.
//!
//! # Model and data
//! As Pinocchio's `Model` / `Data`: a [`TeamModel`] holds what is constant for a team (grasp points,
//! the blocks of the chosen right inverse of `G`) and is built once, at configuration (it allocates);
//! a [`TeamData`] is the preallocated workspace of one evaluation ([`TeamModel::data`]). Everything
//! per step ([`TeamModel::split`], the free functions) writes into caller-provided slices and
//! allocates nothing.
//!
//! # Conventions
//! Wrenches are `(f; tau)` in object axes, at the grasp points `rho_i` (object frame, from the centre
//! of mass); `G_i (f; tau) = (f; tau + rho_i x f)` (4), `G_i^-1 (f; tau) = (f; tau - rho_i x f)`.
//! (24)-(26) are linear, so they hold for either sign convention of the wrenches (load on the gripper,
//! or wrench on the object) as long as all arms use the same one.

use crate::errors::ControlError;
use crate::grasp::{twist_transformation, twist_transformation_inverse};
use nalgebra::{Isometry3, Matrix6, UnitQuaternion, Vector3, Vector6};

fn size_error(grasps: usize, wrenches: usize, outputs: usize) -> ControlError {
    ControlError::TeamSize {
        grasps,
        wrenches,
        outputs,
    }
}

/// `Ok(n)` when `rho` and `f` describe the same non-empty team and `out` has room for it.
fn team_size(rho: usize, f: usize, out: usize) -> Result<usize, ControlError> {
    if rho != f || out < f || f == 0 {
        return Err(size_error(rho, f, out));
    }
    Ok(f)
}

/// Net object wrench (23): `f_obj^o = G f^o = sum_i G_i f_i^o = sum_i (f_i; tau_i + rho_i x f_i)`.
/// Pairs `rho[i]` with `f[i]` (the shorter slice sets the team).
pub fn object_wrench(rho: &[Vector3<f64>], f: &[Vector6<f64>]) -> Vector6<f64> {
    let mut out = Vector6::zeros();
    for (r, w) in rho.iter().zip(f) {
        let fi = w.fixed_rows::<3>(0).into_owned();
        let ti = w.fixed_rows::<3>(3).into_owned();
        let t = ti + r.cross(&fi);
        out += Vector6::new(fi.x, fi.y, fi.z, t.x, t.y, t.z);
    }
    out
}

/// Block `i` of the no-squeeze pseudo-inverse (25) applied to an object wrench `(F; T)`, for a team of
/// `n_arms` arms: `(1/N) G_i^-1 f_obj = (F / N; (T - rho_i x F) / N)`. Needs only this arm's `rho_i`.
#[inline]
pub fn no_squeeze_share(n_arms: usize, rho: &Vector3<f64>, f_obj: &Vector6<f64>) -> Vector6<f64> {
    let f = f_obj.fixed_rows::<3>(0).into_owned();
    let t = f_obj.fixed_rows::<3>(3).into_owned();
    let n = n_arms as f64;
    let ti = t - rho.cross(&f);
    Vector6::new(f.x / n, f.y / n, f.z / n, ti.x / n, ti.y / n, ti.z / n)
}

/// Internal part (24) of arm `i` alone, from its own wrench `f_i` and the net object wrench
/// `f_obj = G f` (23): `f_int,i = f_i - (1/N) G_i^-1 f_obj` (no-squeeze inverse (25)). All an arm needs
/// from the team is the one 6-vector `f_obj`.
#[inline]
pub fn internal_of(
    n_arms: usize,
    rho: &Vector3<f64>,
    f_i: &Vector6<f64>,
    f_obj: &Vector6<f64>,
) -> Vector6<f64> {
    f_i - no_squeeze_share(n_arms, rho, f_obj)
}

/// The no-squeeze pseudo-inverse (25) applied to an object wrench: `out[i] = (1/N) G_i^-1 f_obj` for
/// the `N = rho.len()` arms (`out` must have room for them; extra entries are left alone).
pub fn distribute(
    rho: &[Vector3<f64>],
    f_obj: &Vector6<f64>,
    out: &mut [Vector6<f64>],
) -> Result<(), ControlError> {
    let n = team_size(rho.len(), rho.len(), out.len())?;
    for (o, r) in out.iter_mut().zip(rho) {
        *o = no_squeeze_share(n, r, f_obj);
    }
    Ok(())
}

/// External part (26): `f_ext^o = G^dagger G f^o` with the no-squeeze inverse (25), the per-arm
/// wrenches that move the object. `external[i]` receives arm `i`'s part (the first `f.len()`
/// entries). A size mismatch (or an empty team) is an error, never a panic.
pub fn external_wrench(
    rho: &[Vector3<f64>],
    f: &[Vector6<f64>],
    external: &mut [Vector6<f64>],
) -> Result<(), ControlError> {
    per_arm(rho, f, external, |n, r, _, w| no_squeeze_share(n, r, w))
}

/// Internal part (24): `f_int^o = (I - G^dagger G) f^o` with the no-squeeze inverse (25), the per-arm
/// wrenches in the null space of `G` (stress on the object, no net motion): `rho` the grasp points,
/// `f` the wrenches `f_i^o` (object axes, at the grasp points), `internal[i]` receives `f_int,i^o`
/// (the first `f.len()` entries). The external part (26) is `f - internal`. Allocation free; a size
/// mismatch (or an empty team) is an error, never a panic.
pub fn internal_wrench(
    rho: &[Vector3<f64>],
    f: &[Vector6<f64>],
    internal: &mut [Vector6<f64>],
) -> Result<(), ControlError> {
    per_arm(rho, f, internal, internal_of)
}

/// `out[i] = each(N, rho_i, f_i, G f)` for the team of `rho`, `f` (sizes checked).
fn per_arm(
    rho: &[Vector3<f64>],
    f: &[Vector6<f64>],
    out: &mut [Vector6<f64>],
    each: impl Fn(usize, &Vector3<f64>, &Vector6<f64>, &Vector6<f64>) -> Vector6<f64>,
) -> Result<(), ControlError> {
    let n = team_size(rho.len(), f.len(), out.len())?;
    let w = object_wrench(rho, f);
    for ((o, r), fi) in out.iter_mut().zip(rho).zip(f) {
        *o = each(n, r, fi, &w);
    }
    Ok(())
}

/// Validates capacity shares (each finite and `>= 0`, at least one `> 0`) and writes them normalised
/// to sum 1 into `out` (`c_i / sum_j c_j`; `out.len() >= shares.len()`).
pub fn normalised_shares(shares: &[f64], out: &mut [f64]) -> Result<(), ControlError> {
    for (i, c) in shares.iter().enumerate() {
        if !(c.is_finite() && *c >= 0.0) {
            return Err(ControlError::param(
                &format!("load_share[{i}]"),
                format!("must be finite and >= 0, got {c}"),
            ));
        }
    }
    let s: f64 = shares.iter().sum();
    if s <= 0.0 {
        return Err(ControlError::param(
            "load_share",
            "at least one share must be > 0",
        ));
    }
    if out.len() < shares.len() {
        return Err(size_error(shares.len(), shares.len(), out.len()));
    }
    for (o, c) in out.iter_mut().zip(shares) {
        *o = c / s;
    }
    Ok(())
}

fn check_weight(i: usize, w: &Matrix6<f64>) -> Result<(), ControlError> {
    if w.iter().any(|x| !x.is_finite()) {
        return Err(ControlError::param(
            &format!("weight[{i}]"),
            "has a non-finite entry",
        ));
    }
    let asym = (w - w.transpose()).amax();
    if asym > 1e-9 * (1.0 + w.amax()) {
        return Err(ControlError::param(
            &format!("weight[{i}]"),
            format!("is not symmetric (max |W - W^T| = {asym:.3e})"),
        ));
    }
    let e = w.symmetric_eigenvalues().min();
    if e < -1e-9 * (1.0 + w.amax()) {
        return Err(ControlError::param(
            &format!("weight[{i}]"),
            format!("is not positive semi-definite (smallest eigenvalue {e:.4e})"),
        ));
    }
    Ok(())
}

/// Blocks `B_i = W_i G_i^T (sum_j G_j W_j G_j^T)^-1` (6x6) of the weighted pseudo-inverse
/// `G^+_W = W G^T (G W G^T)^-1` of the grasp matrix (23) for per-arm weights `W_i` (symmetric positive
/// semi-definite, object axes, at the grasp point; the metrics in [`crate::load_distribution`]).
/// With `W_i = (1/N) G_i^-1 G_i^-T` this is the no-squeeze inverse (25). Refuses an empty team, a
/// non-finite grasp point, a non-symmetric/indefinite weight, or weights for which `G W G^T` is
/// singular. Allocation free (configuration time, though: it takes an eigen decomposition).
pub fn weighted_inverse_blocks(
    rho: &[Vector3<f64>],
    weights: &[Matrix6<f64>],
    blocks: &mut [Matrix6<f64>],
) -> Result<(), ControlError> {
    if rho.is_empty() {
        return Err(ControlError::SingularGrasp {
            reason: "no arms".into(),
        });
    }
    team_size(rho.len(), weights.len(), blocks.len())?;
    if rho.iter().any(|r| r.iter().any(|x| !x.is_finite())) {
        return Err(ControlError::param("rho", "non-finite grasp point"));
    }
    for (i, w) in weights.iter().enumerate() {
        check_weight(i, w)?;
    }
    let mut a = Matrix6::zeros();
    for (r, w) in rho.iter().zip(weights) {
        let g = twist_transformation(r);
        a += g * w * g.transpose();
    }
    let a = 0.5 * (a + a.transpose());
    let emin = a.symmetric_eigenvalues().min();
    let chol = a.cholesky().filter(|_| emin > 1e-12 * (1.0 + a.amax()));
    let Some(chol) = chol else {
        return Err(ControlError::SingularGrasp {
            reason: format!(
                "G W G^T is singular (smallest eigenvalue {emin:.3e}): the weighted arms cannot \
                 hold the object in every direction"
            ),
        });
    };
    let a_inv = chol.inverse();
    for ((b, r), w) in blocks.iter_mut().zip(rho).zip(weights) {
        *b = w * twist_transformation(r).transpose() * a_inv;
    }
    Ok(())
}

/// The capacity-share weight `W_i = c_i G_i^-1 G_i^-T` of arm `i` (module doc of
/// [`crate::load_distribution`]): its weighted inverse block is `B_i = c_i G_i^-1`.
pub fn share_weight(share: f64, rho: &Vector3<f64>) -> Matrix6<f64> {
    let gi = twist_transformation_inverse(rho);
    gi * gi.transpose() * share
}

/// Map of a wrist-sensor reading `h_s` (sensor frame, at the sensor origin) to the wrench at the grasp
/// point in object axes, the `f_i^o` of (23):
///
/// `f^o = R_oe R_es f_s`, `tau^o = R_oe (R_es tau_s + p_es x R_es f_s)`,
///
/// with `R_oe = R(eta_i)` the (estimated) end-effector orientation in the object frame and
/// `T_es = (R_es, p_es)` the sensor frame in the end-effector frame (a URDF constant: only fixed joints
/// between them). The reference point moves from the sensor origin to the end-effector (grasp) point,
/// which is where `G_i` (4) expects the wrench. The sign is the sensor's (the wrench the object exerts
/// on the end effector).
#[inline]
pub fn sensor_to_object(
    eta: &UnitQuaternion<f64>,
    sensor_in_ee: &Isometry3<f64>,
    h_s: &Vector6<f64>,
) -> Vector6<f64> {
    let r_es = sensor_in_ee.rotation;
    let f_e = r_es * Vector3::new(h_s[0], h_s[1], h_s[2]);
    let mu_e =
        r_es * Vector3::new(h_s[3], h_s[4], h_s[5]) + sensor_in_ee.translation.vector.cross(&f_e);
    let f = eta * f_e;
    let mu = eta * mu_e;
    Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
}

/// Which right inverse of `G` a [`TeamModel`] splits with.
#[derive(Debug, Clone, PartialEq)]
enum Inverse {
    /// The paper's no-squeeze `G^dagger` (25), closed form.
    NoSqueeze,
    /// A weighted pseudo-inverse, its blocks `B_i`.
    Weighted(Vec<Matrix6<f64>>),
}

/// The constant part of a team (Pinocchio's `Model`): the grasp points `rho_i` and the right inverse
/// of `G` (23) its internal / external split (24) / (26) uses. Built once (allocates); see the module
/// doc. Evaluate with a [`TeamData`] from [`TeamModel::data`].
#[derive(Debug, Clone, PartialEq)]
pub struct TeamModel {
    rho: Vec<Vector3<f64>>,
    inverse: Inverse,
}

/// The workspace of one evaluation of a [`TeamModel`] (Pinocchio's `Data`), sized for its team.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamData {
    /// Net object wrench `G f` (23) of the last [`TeamModel::split`].
    pub object_wrench: Vector6<f64>,
    /// External parts (26), one per arm.
    pub external: Vec<Vector6<f64>>,
    /// Internal parts (24), one per arm.
    pub internal: Vec<Vector6<f64>>,
}

impl TeamModel {
    fn checked_rho(rho: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>, ControlError> {
        if rho.is_empty() {
            return Err(ControlError::SingularGrasp {
                reason: "no arms".into(),
            });
        }
        if rho.iter().any(|r| r.iter().any(|x| !x.is_finite())) {
            return Err(ControlError::param("rho", "non-finite grasp point"));
        }
        Ok(rho.to_vec())
    }

    /// The paper's split: the no-squeeze inverse (25) for the grasp points `rho` (at least one arm).
    pub fn no_squeeze(rho: &[Vector3<f64>]) -> Result<TeamModel, ControlError> {
        Ok(TeamModel {
            rho: Self::checked_rho(rho)?,
            inverse: Inverse::NoSqueeze,
        })
    }

    /// The split of the weighted pseudo-inverse `G^+_W` ([`weighted_inverse_blocks`]).
    pub fn weighted(
        rho: &[Vector3<f64>],
        weights: &[Matrix6<f64>],
    ) -> Result<TeamModel, ControlError> {
        let rho = Self::checked_rho(rho)?;
        let mut blocks = vec![Matrix6::zeros(); rho.len()];
        weighted_inverse_blocks(&rho, weights, &mut blocks)?;
        Ok(TeamModel {
            rho,
            inverse: Inverse::Weighted(blocks),
        })
    }

    /// Stiffness metric `W_i = K_i^o` (arm stiffness in object axes, at the grasp point): the metric in
    /// which every wrench a rigid object displacement produces is external.
    pub fn from_stiffness(
        rho: &[Vector3<f64>],
        stiffness_object: &[Matrix6<f64>],
    ) -> Result<TeamModel, ControlError> {
        Self::weighted(rho, stiffness_object)
    }

    /// Capacity-share metric ([`share_weight`]; shares normalised to sum 1): `B_i = c_i G_i^-1`.
    pub fn from_shares(rho: &[Vector3<f64>], shares: &[f64]) -> Result<TeamModel, ControlError> {
        let mut c = vec![0.0; shares.len()];
        normalised_shares(shares, &mut c)?;
        let w: Vec<Matrix6<f64>> = c
            .iter()
            .zip(rho)
            .map(|(ci, r)| share_weight(*ci, r))
            .collect();
        Self::weighted(rho, &w)
    }

    /// Number of arms `N`.
    pub fn n_arms(&self) -> usize {
        self.rho.len()
    }

    /// The grasp points `rho_i`.
    pub fn rho(&self) -> &[Vector3<f64>] {
        &self.rho
    }

    /// Block `i` (6x6) of the right inverse: `(1/N) G_i^-1` for (25), `B_i` for a weighted one.
    pub fn block(&self, i: usize) -> Matrix6<f64> {
        match &self.inverse {
            Inverse::NoSqueeze => twist_transformation_inverse(&self.rho[i]) / self.n_arms() as f64,
            Inverse::Weighted(b) => b[i],
        }
    }

    /// Part of the object wrench `f_obj` taken by arm `i` (block `i` of the inverse applied to it).
    #[inline]
    pub fn share(&self, i: usize, f_obj: &Vector6<f64>) -> Vector6<f64> {
        match &self.inverse {
            Inverse::NoSqueeze => no_squeeze_share(self.n_arms(), &self.rho[i], f_obj),
            Inverse::Weighted(b) => b[i] * f_obj,
        }
    }

    /// Net object wrench (23) of the stacked wrenches `f` (this team's grasp points).
    #[inline]
    pub fn object_wrench(&self, f: &[Vector6<f64>]) -> Vector6<f64> {
        object_wrench(&self.rho, f)
    }

    /// A workspace for this team.
    pub fn data(&self) -> TeamData {
        TeamData {
            object_wrench: Vector6::zeros(),
            external: vec![Vector6::zeros(); self.n_arms()],
            internal: vec![Vector6::zeros(); self.n_arms()],
        }
    }

    /// Splits the stacked wrenches `f` (one per arm) into their external (26) and internal (24) parts
    /// in `data` (`data.object_wrench = G f`, `data.external[i] = share_i(G f)`,
    /// `data.internal[i] = f_i - data.external[i]`). Allocation free; a wrong size is an error.
    pub fn split(&self, f: &[Vector6<f64>], data: &mut TeamData) -> Result<(), ControlError> {
        let n = self.n_arms();
        team_size(n, f.len(), data.internal.len().min(data.external.len()))?;
        data.object_wrench = object_wrench(&self.rho, f);
        for i in 0..n {
            let e = self.share(i, &data.object_wrench);
            data.external[i] = e;
            data.internal[i] = f[i] - e;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The paper's grasp points (section IV).
    fn paper_rho() -> Vec<Vector3<f64>> {
        [(0.39, -0.24), (0.39, 0.24), (-0.39, -0.28), (-0.39, 0.28)]
            .map(|(x, y)| Vector3::new(x, y, 0.0))
            .to_vec()
    }

    /// `n` grasp points on a circle of radius 0.5 m, slightly staggered in z.
    fn ring(n: usize) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                Vector3::new(0.5 * a.cos(), 0.5 * a.sin(), 0.01 * i as f64)
            })
            .collect()
    }

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn wrench(f: Vector3<f64>, t: Vector3<f64>) -> Vector6<f64> {
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }

    /// Dense `6 x 6N` `G` (23) and the printed `6N x 6` `G^dagger` (25).
    fn dense(rho: &[Vector3<f64>]) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = rho.len();
        let mut g = DMatrix::zeros(6, 6 * n);
        let mut top = DMatrix::zeros(6, 6 * n);
        for (i, r) in rho.iter().enumerate() {
            g.view_mut((0, 6 * i), (6, 6))
                .copy_from(&twist_transformation(r));
            let mut b = Matrix6::identity();
            b.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&crate::so3::skew(r));
            top.view_mut((0, 6 * i), (6, 6)).copy_from(&b);
        }
        (g, top.transpose() / n as f64)
    }

    /// Two arms at `(+-a, 0, 0)`: a symmetric squeeze `(+-F, 0, 0; 0)` is all internal; arm 1 alone
    /// pushing `(0, 0, F)` exerts `G f = (0, 0, F; 0, -aF, 0)`, whose no-squeeze shares are
    /// `(0, 0, F/2; 0)` and `(0, 0, F/2; 0, -aF, 0)`, so the internal parts are `(0, 0, F/2; 0)` and
    /// `(0, 0, -F/2; 0, aF, 0)`.
    #[test]
    fn two_arms_in_closed_form() {
        let a = 0.4;
        let rho = [Vector3::new(a, 0.0, 0.0), Vector3::new(-a, 0.0, 0.0)];
        let mut int = [Vector6::zeros(); 2];
        let mut ext = [Vector6::zeros(); 2];
        let squeeze = [
            Vector6::new(3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(-3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        internal_wrench(&rho, &squeeze, &mut int).unwrap();
        external_wrench(&rho, &squeeze, &mut ext).unwrap();
        assert_eq!(int, squeeze);
        assert!(ext.iter().all(|e| e.norm() == 0.0));
        let big_f = 10.0;
        let one = [
            Vector6::new(0.0, 0.0, big_f, 0.0, 0.0, 0.0),
            Vector6::zeros(),
        ];
        assert_eq!(
            object_wrench(&rho, &one),
            Vector6::new(0.0, 0.0, big_f, 0.0, -a * big_f, 0.0)
        );
        internal_wrench(&rho, &one, &mut int).unwrap();
        let want1 = Vector6::new(0.0, 0.0, big_f / 2.0, 0.0, 0.0, 0.0);
        let want2 = Vector6::new(0.0, 0.0, -big_f / 2.0, 0.0, a * big_f, 0.0);
        assert!((int[0] - want1).norm() < 1e-12, "{}", int[0]);
        assert!((int[1] - want2).norm() < 1e-12, "{}", int[1]);
    }

    /// A pure external wrench (any object wrench distributed with (25)) has no internal part, and its
    /// external part is itself; for 1, 2, 4 and 16 arms.
    #[test]
    fn pure_external_wrench_has_zero_internal_part() {
        let mut s = 5u64;
        for n in [1, 2, 4, 16] {
            let rho = ring(n);
            let w = Vector6::from_fn(|_, _| 20.0 * rnd(&mut s));
            let mut f = vec![Vector6::zeros(); n];
            distribute(&rho, &w, &mut f).unwrap();
            assert!((object_wrench(&rho, &f) - w).norm() < 1e-12, "n = {n}");
            let mut int = vec![Vector6::zeros(); n];
            let mut ext = vec![Vector6::zeros(); n];
            internal_wrench(&rho, &f, &mut int).unwrap();
            external_wrench(&rho, &f, &mut ext).unwrap();
            for i in 0..n {
                assert!(int[i].norm() < 1e-12, "n = {n}, arm {i}: {}", int[i]);
                assert!((ext[i] - f[i]).norm() < 1e-12);
            }
        }
    }

    /// A single arm carries everything: nothing is internal.
    #[test]
    fn one_arm_has_no_internal_wrench() {
        let rho = [Vector3::new(0.3, -0.1, 0.2)];
        let f = [Vector6::new(1.0, -2.0, 3.0, 0.4, 0.5, -0.6)];
        let mut int = [Vector6::repeat(9.0)];
        internal_wrench(&rho, &f, &mut int).unwrap();
        assert!(int[0].norm() < 1e-15, "{}", int[0]);
    }

    /// Opposite arms of a 4- and a 16-arm ring squeezing along their common diameter: all internal,
    /// the others see nothing.
    #[test]
    fn diametral_squeeze_is_internal_for_4_and_16_arms() {
        for n in [4, 16] {
            let rho = ring(n);
            let j = n / 2;
            let d = (rho[j] - rho[0]).normalize() * 7.0;
            let mut f = vec![Vector6::zeros(); n];
            f[0] = wrench(d, Vector3::zeros());
            f[j] = wrench(-d, Vector3::zeros());
            let mut int = vec![Vector6::zeros(); n];
            internal_wrench(&rho, &f, &mut int).unwrap();
            for i in 0..n {
                assert!((int[i] - f[i]).norm() < 1e-12, "n = {n}, arm {i}");
            }
        }
    }

    /// (24) + (26) = f, (24) is in the null space of `G`, both are idempotent, and they match the dense
    /// `I - G^dagger G` with the printed (25); for 1..=16 arms.
    #[test]
    fn split_matches_the_dense_projector_for_every_team_size() {
        let mut s = 7u64;
        for n in 1..=16 {
            let rho: Vec<Vector3<f64>> = (0..n)
                .map(|_| Vector3::new(rnd(&mut s), rnd(&mut s), 0.3 * rnd(&mut s)))
                .collect();
            let f: Vec<Vector6<f64>> = (0..n)
                .map(|_| Vector6::from_fn(|_, _| 30.0 * rnd(&mut s)))
                .collect();
            let (g, gd) = dense(&rho);
            assert!((&g * &gd - DMatrix::<f64>::identity(6, 6)).norm() < 1e-12);
            let p = DMatrix::<f64>::identity(6 * n, 6 * n) - &gd * &g;
            let want = p * DVector::from_iterator(6 * n, f.iter().flat_map(|v| v.iter().copied()));
            let mut int = vec![Vector6::zeros(); n];
            let mut ext = vec![Vector6::zeros(); n];
            internal_wrench(&rho, &f, &mut int).unwrap();
            external_wrench(&rho, &f, &mut ext).unwrap();
            for i in 0..n {
                assert!((int[i] - want.rows(6 * i, 6)).norm() < 1e-10, "n = {n}");
                assert!((int[i] + ext[i] - f[i]).norm() < 1e-10);
            }
            assert!(object_wrench(&rho, &int).norm() < 1e-10);
            let once = int.clone();
            internal_wrench(&rho, &once, &mut int).unwrap();
            for i in 0..n {
                assert!((int[i] - once[i]).norm() < 1e-10);
            }
            // the model / data form gives the same numbers, bit for bit
            let m = TeamModel::no_squeeze(&rho).unwrap();
            let mut d = m.data();
            m.split(&f, &mut d).unwrap();
            assert_eq!(d.internal, once);
            assert_eq!(d.external, ext);
            for i in 0..n {
                assert!((m.block(i) - gd.view((6 * i, 0), (6, 6))).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn sizes_are_checked() {
        let mut out = [Vector6::zeros(); 3];
        let e =
            internal_wrench(&[Vector3::zeros(); 3], &[Vector6::zeros(); 2], &mut out).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::TeamSize {
                    grasps: 3,
                    wrenches: 2,
                    outputs: 3
                }
            ),
            "{e}"
        );
        let mut small = [Vector6::zeros(); 1];
        assert!(
            internal_wrench(&[Vector3::zeros(); 2], &[Vector6::zeros(); 2], &mut small).is_err()
        );
        assert!(external_wrench(&[], &[], &mut out).is_err());
        assert!(distribute(&[], &Vector6::zeros(), &mut out).is_err());
        assert!(TeamModel::no_squeeze(&[]).is_err());
        let m = TeamModel::no_squeeze(&paper_rho()).unwrap();
        let mut d = m.data();
        assert!(m.split(&[Vector6::zeros(); 3], &mut d).is_err());
        // far more arms than any fixed size: fine
        let big = ring(64);
        let mut out = vec![Vector6::zeros(); 64];
        internal_wrench(&big, &vec![Vector6::zeros(); 64], &mut out).unwrap();
    }

    /// Equal shares give the no-squeeze inverse (25); the stiffness metric of equal isotropic arms is
    /// a right inverse whose split leaves a rigid displacement's wrenches all external.
    #[test]
    fn weighted_models() {
        let rho = paper_rho();
        let eq = TeamModel::from_shares(&rho, &[1.0; 4]).unwrap();
        let ns = TeamModel::no_squeeze(&rho).unwrap();
        for i in 0..4 {
            assert!((eq.block(i) - ns.block(i)).norm() < 1e-12);
        }
        let k = Matrix6::from_diagonal(&Vector6::new(800.0, 800.0, 800.0, 60.0, 60.0, 60.0));
        let st = TeamModel::from_stiffness(&rho, &[k; 4]).unwrap();
        let dx = Vector6::new(0.01, -0.02, 0.005, 0.01, 0.02, -0.03);
        let f: Vec<Vector6<f64>> = rho
            .iter()
            .map(|r| k * twist_transformation(r).transpose() * dx)
            .collect();
        let mut d = st.data();
        st.split(&f, &mut d).unwrap();
        assert!(
            d.internal.iter().all(|x| x.norm() < 1e-10),
            "{:?}",
            d.internal
        );
        let w = Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        let parts: Vec<Vector6<f64>> = (0..4).map(|i| st.share(i, &w)).collect();
        assert!((object_wrench(&rho, &parts) - w).norm() < 1e-10);
        // refusals
        assert!(TeamModel::from_shares(&rho, &[0.0; 4]).is_err());
        assert!(TeamModel::from_shares(&rho, &[1.0, -1.0, 1.0, 1.0]).is_err());
        let mut bad = k;
        bad[(0, 1)] = 5.0;
        assert!(TeamModel::from_stiffness(&rho, &[bad; 4]).is_err());
        assert!(TeamModel::from_stiffness(&rho, &[Matrix6::zeros(); 4]).is_err());
    }

    #[test]
    fn shares_are_normalised() {
        let mut c = [0.0; 4];
        normalised_shares(&[3.0, 2.0, 2.0, 3.0], &mut c).unwrap();
        assert_eq!(c, [0.3, 0.2, 0.2, 0.3]);
        let e = normalised_shares(&[1.0, f64::NAN], &mut c).unwrap_err();
        assert!(e.to_string().contains("load_share[1]"), "{e}");
    }

    #[test]
    fn sensor_map_moves_the_reference_point_and_rotates() {
        // sensor 0.135 m behind the ee along its x axis, ee turned 180 deg about z in the object
        let t_es = Isometry3::from_parts(
            nalgebra::Translation3::new(-0.135, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0),
        );
        let eta = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI);
        // independent route: a force at the ee point, expressed in the sensor frame at its origin
        let f_o = Vector3::new(1.0, -2.0, 3.0);
        let tau_o = Vector3::new(0.1, 0.2, -0.3);
        let t_os = Isometry3::from_parts(nalgebra::Translation3::identity(), eta) * t_es;
        let s_o = t_os.translation.vector; // sensor origin, object axes, from the ee point
        let f_s = t_os.rotation.inverse() * f_o;
        let tau_s = t_os.rotation.inverse() * (tau_o + (Vector3::zeros() - s_o).cross(&f_o));
        let got = sensor_to_object(&eta, &t_es, &wrench(f_s, tau_s));
        assert!((got - wrench(f_o, tau_o)).norm() < 1e-12, "{got}");
        // closed form: sensor 0.05 m behind the ee along z, same axes, grasp turned 180 deg about z;
        // a force (2, 0, 0) at the sensor has the torque (0, 0, -0.05) x (2, 0, 0) = (0, -0.1, 0) at the
        // ee point, and both turn by 180 deg about z
        let t_es = Isometry3::translation(0.0, 0.0, -0.05);
        let got = sensor_to_object(&eta, &t_es, &Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0));
        assert!(
            (got - Vector6::new(-2.0, 0.0, 0.0, 0.0, 0.1, 0.0)).norm() < 1e-12,
            "{got}"
        );
    }
}

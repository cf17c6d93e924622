//! Object impedance as the user's parameter (issue 9; the paper's (27) and the remark after (28):
//! "equivalent object impedance parameters can be computed ... by means of `M_i, D_i, K_i` and a given
//! grasp geometry"). The user gives the desired object impedance `(M_o, D_o, K_o)`; the team turns it
//! into per-arm impedances (28), block-diagonal per arm, with per-arm shares.
//!
//! # Composition and its inverse (derived; see also [`crate::tuning`])
//! A rigid object displaced by `delta x_o` (object frame, at the centre of mass) moves grasp `i` by
//! `G_i^T delta x_o` (4); each arm answers with its impedance, carried back by `G_i` (23):
//! `X_o = sum_i G_i X_i^o G_i^T` for `X in {M, D, K}` (27), `X_i^o = R_oi X_i R_oi^T` the arm matrix in
//! object axes. For a block-diagonal `X_i^o = blockdiag(A_i, B_i)`:
//! `G_i X_i^o G_i^T = [A_i, -A_i S(rho_i); S(rho_i) A_i, B_i - S(rho_i) A_i S(rho_i)]`.
//!
//! With shares `c_i` (normalised, default equal) the inverse map used here is
//! - translational: `A_i = c_i X_o,tt`;
//! - rotational: `B_i = c_i (X_o,rr - Sigma)`, with the **grasp spread**
//!   `Sigma = sum_j -S(rho_j) A_j S(rho_j)` (positive semi-definite: `-S A S = S^T A S`), the rotational
//!   impedance the translational arm impedances already give through the lever arms.
//!
//! Composing back: translational `sum A_i = X_tt`, rotational `sum (B_i - S A_i S) = X_rr - Sigma + Sigma
//! = X_rr`, coupling `-sum A_i S(rho_i) = -X_tt S(sum c_i rho_i)`: exact (the round trip of the tests)
//! when the share-weighted grasp centroid `sum c_i rho_i` is the centre of mass, e.g. the paper's grasp
//! with equal shares. Otherwise block-diagonal arms cannot avoid that coupling: it is refused unless
//! below `coupling_tolerance` (relative), and the realised object impedance (with the coupling) is
//! returned.
//!
//! # Refusal: rotational impedance below the grasp spread
//! `B_i` must be positive semi-definite (positive definite for `M`). If `X_o,rr - Sigma` has a negative
//! eigenvalue with eigenvector `u`, the requested rotational impedance about `u`, `u^T X_o,rr u`, is
//! lower than the bound `u^T Sigma u` the grasp spread allows: [`ControlError::BelowGraspSpread`] names
//! the quantity, the axis, the requested value and the bound. (Paper grasp, `K_tt = 800 N/m`: about z the
//! bound is `200 sum (x_i^2 + y_i^2) = 176.1 N m/rad`.)

use crate::errors::ControlError;
use crate::grasp::GraspGeometry;
use crate::impedance::{impedance_stability, Discretisation, ImpedanceGains, StabilityReport};
use crate::so3::skew;
use crate::team::normalised_shares;
use crate::tuning::rotate_matrix;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Desired object impedance (27): translational and rotational blocks of `M_o, D_o, K_o` (object
/// frame, at the centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectImpedance {
    pub m_t: Matrix3<f64>,
    pub m_r: Matrix3<f64>,
    pub d_t: Matrix3<f64>,
    pub d_r: Matrix3<f64>,
    pub k_t: Matrix3<f64>,
    pub k_r: Matrix3<f64>,
}

impl ObjectImpedance {
    /// Isotropic blocks `x_t I3`, `x_r I3`.
    pub fn isotropic(m_t: f64, m_r: f64, d_t: f64, d_r: f64, k_t: f64, k_r: f64) -> Self {
        let i = Matrix3::identity();
        ObjectImpedance {
            m_t: i * m_t,
            m_r: i * m_r,
            d_t: i * d_t,
            d_r: i * d_r,
            k_t: i * k_t,
            k_r: i * k_r,
        }
    }
    /// The diagonal blocks of 6x6 object gains (the coupling blocks are dropped).
    pub fn from_gains(g: &ImpedanceGains) -> Self {
        let tt = |x: &Matrix6<f64>| x.fixed_view::<3, 3>(0, 0).into_owned();
        let rr = |x: &Matrix6<f64>| x.fixed_view::<3, 3>(3, 3).into_owned();
        ObjectImpedance {
            m_t: tt(&g.m),
            m_r: rr(&g.m),
            d_t: tt(&g.d),
            d_r: rr(&g.d),
            k_t: tt(&g.k),
            k_r: rr(&g.k),
        }
    }
    /// As 6x6 block-diagonal gains.
    pub fn to_gains(&self) -> ImpedanceGains {
        ImpedanceGains {
            m: blockdiag(&self.m_t, &self.m_r),
            d: blockdiag(&self.d_t, &self.d_r),
            k: blockdiag(&self.k_t, &self.k_r),
        }
    }
}

fn blockdiag(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(b);
    x
}

/// Per-arm impedances realising a desired object impedance (one entry per arm, any number of arms).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmImpedanceSplit {
    /// Normalised shares used.
    pub shares: Vec<f64>,
    /// Arm impedances (28) in their end-effector frames `Sigma_i` (block-diagonal).
    pub arms: Vec<ImpedanceGains>,
    /// The same in object axes (`X_i^o = R_oi X_i R_oi^T`): the stiffness metric of the internal-force
    /// feedback ([`crate::load_distribution::WeightedPseudoInverse::from_stiffness`]).
    pub arms_object_axes: Vec<ImpedanceGains>,
    /// Object impedance the arms realise, `sum_i G_i X_i^o G_i^T` (27), with any imposed coupling.
    pub realised: ImpedanceGains,
    /// Grasp spread `Sigma` of `M`, `D`, `K` (the lower bounds on the rotational blocks).
    pub spread_m: Matrix3<f64>,
    pub spread_d: Matrix3<f64>,
    pub spread_k: Matrix3<f64>,
}

impl ArmImpedanceSplit {
    /// Stability of every arm's discretised impedance (28) at `ts` (first refusal wins, named by arm).
    pub fn check_stability(
        &self,
        ts: f64,
        scheme: Discretisation,
    ) -> Result<Vec<StabilityReport>, ControlError> {
        self.arms
            .iter()
            .enumerate()
            .map(|(i, a)| {
                impedance_stability(a, ts, scheme).map_err(|e| ControlError::UnstableImpedance {
                    reason: format!("arm {i}: {e}"),
                })
            })
            .collect()
    }
}

/// Grasp spread `Sigma = sum_i -S(rho_i) A_i S(rho_i)` for per-arm translational blocks `A_i`
/// (object axes): the rotational impedance they give through the lever arms.
pub fn grasp_spread(grasps: &[GraspGeometry], translational: &[Matrix3<f64>]) -> Matrix3<f64> {
    let mut s = Matrix3::zeros();
    for (g, a) in grasps.iter().zip(translational) {
        let r = skew(&g.rho);
        s -= r * a * r;
    }
    0.5 * (s + s.transpose())
}

/// Object impedance (27) composed from arm impedances given in their end-effector frames.
pub fn compose_object_impedance(
    grasps: &[GraspGeometry],
    arms: &[ImpedanceGains],
) -> ImpedanceGains {
    crate::tuning::object_impedance(grasps, arms)
}

fn check_block(name: &str, x: &Matrix3<f64>) -> Result<(), ControlError> {
    if x.iter().any(|v| !v.is_finite()) || (x - x.transpose()).amax() > 1e-9 * (1.0 + x.amax()) {
        return Err(ControlError::param(name, "must be finite and symmetric"));
    }
    Ok(())
}

struct Split {
    arms_o: Vec<Matrix6<f64>>,
    spread: Matrix3<f64>,
}

fn split_one(
    quantity: &str,
    grasps: &[GraspGeometry],
    c: &[f64],
    tt: &Matrix3<f64>,
    rr: &Matrix3<f64>,
    strict: bool,
) -> Result<Split, ControlError> {
    check_block(&format!("object {quantity}_t"), tt)?;
    check_block(&format!("object {quantity}_r"), rr)?;
    let et = tt.symmetric_eigenvalues().min();
    if et < -1e-12 * (1.0 + tt.amax()) || (strict && et <= 0.0) {
        return Err(ControlError::Unrealisable {
            reason: format!(
                "object translational {quantity} must be positive {}definite (smallest eigenvalue {et:.4})",
                if strict { "" } else { "semi-" }
            ),
        });
    }
    let a: Vec<Matrix3<f64>> = c.iter().map(|ci| tt * *ci).collect();
    let spread = grasp_spread(grasps, &a);
    let rest = rr - spread;
    let rest = 0.5 * (rest + rest.transpose());
    let eig = rest.symmetric_eigen();
    let (k, emin) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |acc, (k, &e)| if e < acc.1 { (k, e) } else { acc },
        );
    let scale = 1e-9 * (1.0 + rr.amax() + spread.amax());
    if emin < -scale || (strict && emin <= scale) {
        let u: Vector3<f64> = eig.eigenvectors.column(k).into_owned();
        return Err(ControlError::BelowGraspSpread {
            quantity: quantity.to_string(),
            axis: [u.x, u.y, u.z],
            requested: (u.transpose() * rr * u)[0],
            bound: (u.transpose() * spread * u)[0],
        });
    }
    let arms_o = a
        .iter()
        .zip(c)
        .map(|(ai, ci)| blockdiag(ai, &(rest * *ci)))
        .collect();
    Ok(Split { arms_o, spread })
}

/// Per-arm block-diagonal impedances (28) realising the desired object impedance (27) with the
/// shares `shares` (one per arm, normalised; `[1.0; N]` for equal shares), for any number of arms. `coupling_tolerance` bounds the relative
/// translation-rotation coupling `|X_tt S(sum c_i rho_i)| / (|X_tt| max |rho_i|)` block-diagonal arms
/// impose when the share-weighted grasp centroid is off the centre of mass (module doc). Refuses, with
/// the reason and the bound, a rotational block below the grasp spread.
pub fn arm_impedances_from_object(
    grasps: &[GraspGeometry],
    desired: &ObjectImpedance,
    shares: &[f64],
    coupling_tolerance: f64,
) -> Result<ArmImpedanceSplit, ControlError> {
    if grasps.is_empty() {
        return Err(ControlError::Unrealisable {
            reason: "no arms".into(),
        });
    }
    if shares.len() != grasps.len() {
        return Err(ControlError::param(
            "load_share",
            format!(
                "needs one share per arm ({} arms), got {}",
                grasps.len(),
                shares.len()
            ),
        ));
    }
    if grasps.iter().any(|g| {
        g.rho
            .iter()
            .chain(g.eta.coords.iter())
            .any(|x| !x.is_finite())
    }) {
        return Err(ControlError::param("grasp", "non-finite grasp"));
    }
    if !(coupling_tolerance.is_finite() && coupling_tolerance >= 0.0) {
        return Err(ControlError::param(
            "coupling_tolerance",
            format!("must be finite and >= 0, got {coupling_tolerance}"),
        ));
    }
    let mut c = vec![0.0; shares.len()];
    normalised_shares(shares, &mut c)?;
    let centroid: Vector3<f64> = grasps.iter().zip(&c).map(|(g, ci)| g.rho * *ci).sum();
    let max_rho = grasps.iter().map(|g| g.rho.norm()).fold(0.0, f64::max);
    for (q, tt) in [
        ("M", &desired.m_t),
        ("D", &desired.d_t),
        ("K", &desired.k_t),
    ] {
        let coupling = tt * skew(&centroid);
        let rel = coupling.norm() / (tt.norm() * max_rho).max(1e-300);
        if coupling.norm() > 0.0 && rel > coupling_tolerance {
            return Err(ControlError::Unrealisable {
                reason: format!(
                    "block-diagonal arm impedances impose the translation-rotation coupling \
                     -{q}_tt S(sum c_i rho_i) with the share-weighted grasp centroid sum c_i rho_i = \
                     ({:.4}, {:.4}, {:.4}) m off the centre of mass (relative size {rel:.3e} > \
                     coupling_tolerance {coupling_tolerance:.3e}); choose shares centred on the centre \
                     of mass or accept the coupling",
                    centroid.x, centroid.y, centroid.z
                ),
            });
        }
    }
    let m = split_one("M", grasps, &c, &desired.m_t, &desired.m_r, true)?;
    let d = split_one("D", grasps, &c, &desired.d_t, &desired.d_r, false)?;
    let k = split_one("K", grasps, &c, &desired.k_t, &desired.k_r, false)?;
    let arms_object_axes: Vec<ImpedanceGains> = (0..grasps.len())
        .map(|i| ImpedanceGains {
            m: m.arms_o[i],
            d: d.arms_o[i],
            k: k.arms_o[i],
        })
        .collect();
    let arms: Vec<ImpedanceGains> = grasps
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let r_io = g.eta.to_rotation_matrix().into_inner().transpose();
            ImpedanceGains {
                m: rotate_matrix(&m.arms_o[i], &r_io),
                d: rotate_matrix(&d.arms_o[i], &r_io),
                k: rotate_matrix(&k.arms_o[i], &r_io),
            }
        })
        .collect();
    Ok(ArmImpedanceSplit {
        shares: c,
        realised: compose_object_impedance(grasps, &arms),
        arms,
        arms_object_axes,
        spread_m: m.spread,
        spread_d: d.spread,
        spread_k: k.spread,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use proptest::prelude::*;

    fn paper_grasps() -> [GraspGeometry; 4] {
        [
            GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
            GraspGeometry::from_paper([0.39, 0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
            GraspGeometry::from_paper([-0.39, -0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
            GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
        ]
    }

    #[test]
    fn paper_object_impedance_gives_back_the_paper_arms() {
        let g = paper_grasps();
        let o = compose_object_impedance(&g, &[ImpedanceGains::paper(); 4]);
        let split =
            arm_impedances_from_object(&g, &ObjectImpedance::from_gains(&o), &[1.0; 4], 1e-9)
                .unwrap();
        for a in &split.arms {
            assert!((a.k - ImpedanceGains::paper().k).amax() < 1e-9);
            assert!((a.d - ImpedanceGains::paper().d).amax() < 1e-9);
            assert!((a.m - ImpedanceGains::paper().m).amax() < 1e-9);
        }
        assert!((split.realised.k - o.k).amax() < 1e-9);
        // closed-form bound about z: 200 * sum (x^2 + y^2)
        let sxy: f64 = g.iter().map(|x| x.rho.x.powi(2) + x.rho.y.powi(2)).sum();
        assert!((split.spread_k[(2, 2)] - 200.0 * sxy).abs() < 1e-9);
        assert!((200.0 * sxy - 176.08).abs() < 1e-3);
    }

    #[test]
    fn round_trip_with_unequal_centred_shares() {
        // shares symmetric about both axes of a symmetric grasp: centroid at the centre of mass
        let g = [
            GraspGeometry::from_paper([0.4, -0.25, 0.0], [0.0, 0.0, 0.0, 1.0]),
            GraspGeometry::from_paper([0.4, 0.25, 0.0], [0.0, 0.0, 0.0, 1.0]),
            GraspGeometry::from_paper([-0.4, -0.25, 0.0], [1.0, 0.0, 0.0, 0.0]),
            GraspGeometry::from_paper([-0.4, 0.25, 0.0], [1.0, 0.0, 0.0, 0.0]),
        ];
        let want = ObjectImpedance::isotropic(24.0, 8.0, 800.0, 250.0, 800.0, 250.0);
        let split = arm_impedances_from_object(&g, &want, &[0.3, 0.2, 0.2, 0.3], 0.0).unwrap();
        let back = compose_object_impedance(&g, &split.arms);
        let w = want.to_gains();
        assert!((back.k - w.k).amax() < 1e-9, "{}", back.k);
        assert!((back.d - w.d).amax() < 1e-9);
        assert!((back.m - w.m).amax() < 1e-9);
        // translational stiffness in proportion to the shares, block-diagonal in the arm frames
        assert!((split.arms[0].k[(0, 0)] - 240.0).abs() < 1e-9);
        assert!((split.arms[1].k[(0, 0)] - 160.0).abs() < 1e-9);
        for a in &split.arms {
            assert!(a.k.fixed_view::<3, 3>(0, 3).amax() < 1e-12);
        }
        assert!(split
            .check_stability(0.001, Discretisation::ExactZoh)
            .is_ok());
    }

    #[test]
    fn refuses_rotational_stiffness_below_the_spread_with_the_bound() {
        let g = paper_grasps();
        // about x the spread is 200 sum y^2 = 54.4, about y 200 sum x^2 = 121.7, about z 176.1
        let mut want = ObjectImpedance::isotropic(24.0, 10.0, 800.0, 200.0, 800.0, 60.0);
        want.k_r[(1, 1)] = 150.0;
        let e = arm_impedances_from_object(&g, &want, &[1.0; 4], 1e-9).unwrap_err();
        match &e {
            ControlError::BelowGraspSpread {
                quantity,
                axis,
                requested,
                bound,
            } => {
                assert_eq!(quantity, "K");
                assert!((axis[2].abs() - 1.0).abs() < 1e-9, "{axis:?}");
                assert!((requested - 60.0).abs() < 1e-9);
                assert!((bound - 176.08).abs() < 1e-3);
            }
            other => panic!("unexpected {other}"),
        }
        let msg = e.to_string();
        assert!(msg.contains("too low") && msg.contains("176.08"), "{msg}");
        // the mass needs strictly more than the spread
        let sxy: f64 = g.iter().map(|x| x.rho.x.powi(2) + x.rho.y.powi(2)).sum();
        let mut m_eq = ObjectImpedance::isotropic(24.0, 10.0, 800.0, 200.0, 800.0, 200.0);
        m_eq.m_r[(2, 2)] = 6.0 * sxy;
        let e = arm_impedances_from_object(&g, &m_eq, &[1.0; 4], 1e-9).unwrap_err();
        assert!(
            matches!(e, ControlError::BelowGraspSpread { ref quantity, .. } if quantity == "M"),
            "{e}"
        );
    }

    #[test]
    fn off_centre_shares_are_refused_or_accepted_with_the_coupling() {
        let g = paper_grasps();
        let want = ObjectImpedance::isotropic(24.0, 8.0, 800.0, 250.0, 800.0, 250.0);
        // paper grasp, shares 0.3/0.2/0.2/0.3: centroid (0, 0.004, 0)
        let e = arm_impedances_from_object(&g, &want, &[0.3, 0.2, 0.2, 0.3], 1e-6).unwrap_err();
        assert!(e.to_string().contains("0.0040"), "{e}");
        let split = arm_impedances_from_object(&g, &want, &[0.3, 0.2, 0.2, 0.3], 0.05).unwrap();
        // diagonal blocks as requested, the coupling is -K_tt S(centroid)
        let c = -want.k_t * skew(&Vector3::new(0.0, 0.004, 0.0));
        assert!((split.realised.k.fixed_view::<3, 3>(0, 3) - c).amax() < 1e-9);
        assert!((split.realised.k.fixed_view::<3, 3>(3, 3) - want.k_r).amax() < 1e-9);
    }

    proptest! {
        #[test]
        fn round_trip_random_grasps_and_shares(
            rho in proptest::array::uniform3(proptest::array::uniform3(-0.5..0.5f64)),
            ang in proptest::array::uniform4(-3.0..3.0f64),
            c in proptest::array::uniform3(0.1..1.0f64),
            kt in 100.0..1000.0f64, extra in 1.0..50.0f64,
        ) {
            // 4th grasp point chosen so that the share-weighted centroid is the centre of mass
            let r = rho.map(Vector3::from);
            let c4 = 0.5;
            let s: Vector3<f64> = (0..3).map(|i| r[i] * c[i]).sum();
            let r4 = -s / c4;
            let rs = [r[0], r[1], r[2], r4];
            let grasps: [GraspGeometry; 4] = core::array::from_fn(|i| {
                GraspGeometry::new(rs[i], UnitQuaternion::from_euler_angles(0.1 * i as f64, -0.2, ang[i]))
            });
            let shares = [c[0], c[1], c[2], c4];
            // rotational blocks: the spread plus a margin (always realisable)
            let cn = crate::load_distribution::normalised_shares(&shares).unwrap();
            let a: [Matrix3<f64>; 4] = core::array::from_fn(|i| Matrix3::identity() * kt * cn[i]);
            let spread = grasp_spread(&grasps, &a);
            let mut want = ObjectImpedance::isotropic(20.0, 1.0, kt, 5.0, kt, 5.0);
            want.k_r = spread + Matrix3::identity() * extra;
            want.d_r = spread + Matrix3::identity() * extra;
            want.m_r = grasp_spread(&grasps, &a.map(|x| x * (20.0 / kt))) + Matrix3::identity();
            let split = arm_impedances_from_object(&grasps, &want, &shares, 1e-9).unwrap();
            let back = compose_object_impedance(&grasps, &split.arms);
            let w = want.to_gains();
            prop_assert!((back.k - w.k).amax() < 1e-8 * kt);
            prop_assert!((back.d - w.d).amax() < 1e-8 * kt);
            prop_assert!((back.m - w.m).amax() < 1e-8 * 20.0);
            // below the spread by a margin: refused
            want.k_r = spread - Matrix3::identity() * 0.5;
            let refused = matches!(
                arm_impedances_from_object(&grasps, &want, &shares, 1e-9),
                Err(ControlError::BelowGraspSpread { .. })
            );
            prop_assert!(refused);
        }
    }
}

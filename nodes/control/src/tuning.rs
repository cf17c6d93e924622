//! Object impedance (27) <-> arm impedances (28) (section III-A, "equivalent object impedance
//! parameters can be computed by means of `M_i, D_i, K_i` and a given grasp geometry").
//!
//! # Derivation
//! Rigid grasps: a small object displacement `delta x_o` (object frame, at the centre of mass) moves
//! end effector `i` by `delta x_i = G_i^T delta x_o` (object axes) (4)-(5). Each arm impedance answers
//! with `-K_i delta x_i` at its grasp point, which `G_i` carries to the centre of mass (23):
//! `f_obj = -sum_i G_i K_i G_i^T delta x_o`. The same holds for velocities (damping) and accelerations
//! (virtual inertia, from the kinetic energy `1/2 sum xdot_i^T M_i xdot_i`), hence
//! `X_o = sum_i G_i X_i^o G_i^T` for `X in {M, D, K}` (27), with `X_i^o = R_oi X_i R_oi^T` the arm
//! matrix (given in the end-effector frame `Sigma_i`) in object axes. For block-diagonal
//! `X_i^o = blockdiag(A_i, B_i)`:
//! `G_i X_i^o G_i^T = [A_i, -A_i S(rho_i); S(rho_i) A_i, B_i - S(rho_i) A_i S(rho_i)]`:
//! translational stiffness adds, and it adds rotational stiffness `-S A S = A |rho|^2 - ...` through
//! the grasp spread.
//!
//! The inverse map gives every arm the same share: `A = X_o,tt / N`, `B = (X_o,rr + sum S_i A S_i)/N`.
//! It is refused (with the reason) when `B` would not be positive (semi-)definite, i.e. when the
//! requested object rotational impedance is lower than the translational arm impedance times the grasp
//! spread already gives, or when the requested translation-rotation coupling differs from the one the
//! grasp geometry imposes (`-A S(sum rho_i)`, zero when the grasp points are centred on the centre of mass).

use crate::errors::ControlError;
use crate::grasp::{block_diag_rot, twist_transformation, GraspGeometry};
use crate::impedance::ImpedanceGains;
use crate::so3::skew;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Rotate a 6x6 impedance matrix by `blockdiag(R, R)`: `X' = R6 X R6^T`.
pub fn rotate_matrix(x: &Matrix6<f64>, r: &Matrix3<f64>) -> Matrix6<f64> {
    let r6 = block_diag_rot(r);
    r6 * x * r6.transpose()
}

/// Rotate all three gain matrices.
pub fn rotate_gains(g: &ImpedanceGains, r: &Matrix3<f64>) -> ImpedanceGains {
    ImpedanceGains {
        m: rotate_matrix(&g.m, r),
        d: rotate_matrix(&g.d, r),
        k: rotate_matrix(&g.k, r),
    }
}

fn object_matrix(
    grasps: &[GraspGeometry],
    arms: &[ImpedanceGains],
    x: fn(&ImpedanceGains) -> &Matrix6<f64>,
) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    for (g, a) in grasps.iter().zip(arms) {
        let r_oi = g.eta.to_rotation_matrix().into_inner();
        let gi = twist_transformation(&g.rho);
        out += gi * rotate_matrix(x(a), &r_oi) * gi.transpose();
    }
    out
}

/// Object impedance (27) realised by the arm impedances (28): `X_o = sum_i G_i R_oi X_i R_oi^T G_i^T`.
/// Arm gains in their end-effector frames `Sigma_i`, object gains in the object frame at the centre of mass.
/// Any number of arms (`grasps[i]` pairs with `arms[i]`).
pub fn object_impedance(grasps: &[GraspGeometry], arms: &[ImpedanceGains]) -> ImpedanceGains {
    ImpedanceGains {
        m: object_matrix(grasps, arms, |a| &a.m),
        d: object_matrix(grasps, arms, |a| &a.d),
        k: object_matrix(grasps, arms, |a| &a.k),
    }
}

fn split(x: &Matrix6<f64>) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    (
        x.fixed_view::<3, 3>(0, 0).into_owned(),
        x.fixed_view::<3, 3>(0, 3).into_owned(),
        x.fixed_view::<3, 3>(3, 3).into_owned(),
    )
}

fn distribute<const N: usize>(
    name: &str,
    grasps: &[GraspGeometry; N],
    xo: &Matrix6<f64>,
    strict: bool,
) -> Result<[Matrix6<f64>; N], ControlError> {
    let n = N as f64;
    if xo.iter().any(|v| !v.is_finite()) || (xo - xo.transpose()).amax() > 1e-9 * (1.0 + xo.amax())
    {
        return Err(ControlError::Unrealisable {
            reason: format!("object {name} must be finite and symmetric"),
        });
    }
    let (tt, tr, rr) = split(xo);
    let a = tt / n;
    let ea = a.symmetric_eigenvalues().min();
    if ea < -1e-12 || (strict && ea <= 0.0) {
        return Err(ControlError::Unrealisable { reason: format!("object translational {name} must be positive {}definite (smallest eigenvalue {:.4})", if strict { "" } else { "semi-" }, ea * n) });
    }
    let sum_rho: Vector3<f64> = grasps.iter().map(|g| g.rho).sum();
    let coupling = -a * skew(&sum_rho);
    if (coupling - tr).amax() > 1e-9 * (1.0 + xo.amax()) {
        return Err(ControlError::Unrealisable {
            reason: format!(
                "object {name}: block-diagonal arm impedances impose the translation-rotation coupling -({name}_tt/N) S(sum rho) = {:?} (grasp points not centred on the centre of mass); requested {:?}",
                coupling.as_slice(),
                tr.as_slice()
            ),
        });
    }
    let mut spread = Matrix3::zeros();
    for g in grasps {
        let s = skew(&g.rho);
        spread -= s * a * s;
    }
    let b = (rr - spread) / n;
    let eb = b.symmetric_eigenvalues().min();
    if eb < -1e-9 || (strict && eb <= 0.0) {
        let need = spread.symmetric_eigenvalues().max();
        return Err(ControlError::Unrealisable {
            reason: format!(
                "object rotational {name} is lower than the grasp spread allows: the translational arm {name} alone already gives a rotational {name} of up to {need:.3} (eigenvalues of sum -S(rho) A S(rho)), so every arm would need a negative rotational {name} (smallest eigenvalue {:.4}); raise the rotational {name} or lower the translational one",
                eb * n
            ),
        });
    }
    Ok(core::array::from_fn(|i| {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&b);
        // back to the end-effector frame
        rotate_matrix(
            &x,
            &grasps[i].eta.to_rotation_matrix().into_inner().transpose(),
        )
    }))
}

/// Arm impedances (28), block-diagonal per arm (end-effector frames), that realise the object impedance
/// `desired` (27) with equal shares. Refuses, with the reason, what block-diagonal arm impedances cannot
/// realise (see the module doc).
pub fn arm_impedances<const N: usize>(
    grasps: &[GraspGeometry; N],
    desired: &ImpedanceGains,
) -> Result<[ImpedanceGains; N], ControlError> {
    if N == 0 {
        return Err(ControlError::Unrealisable {
            reason: "no arms".into(),
        });
    }
    let m = distribute("M", grasps, &desired.m, true)?;
    let d = distribute("D", grasps, &desired.d, false)?;
    let k = distribute("K", grasps, &desired.k, false)?;
    Ok(core::array::from_fn(|i| ImpedanceGains {
        m: m[i],
        d: d[i],
        k: k[i],
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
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
    fn paper_arms_give_closed_form_object_stiffness() {
        let g = paper_grasps();
        let o = object_impedance(&g, &[ImpedanceGains::paper(); 4]);
        // translational: 4 * 200; rotational about z: 4*10 + 200 * sum(x^2 + y^2)
        let sxy: f64 = g.iter().map(|x| x.rho.x.powi(2) + x.rho.y.powi(2)).sum();
        let sy: f64 = g.iter().map(|x| x.rho.y.powi(2)).sum();
        let sx: f64 = g.iter().map(|x| x.rho.x.powi(2)).sum();
        assert!((o.k[(0, 0)] - 800.0).abs() < 1e-9);
        assert!((o.k[(5, 5)] - (40.0 + 200.0 * sxy)).abs() < 1e-9);
        assert!((o.k[(3, 3)] - (40.0 + 200.0 * sy)).abs() < 1e-9);
        assert!((o.k[(4, 4)] - (40.0 + 200.0 * sx)).abs() < 1e-9);
        // sum rho_x = 0 but sum rho_y = 0 too: no coupling
        assert!(o.k.fixed_view::<3, 3>(0, 3).amax() < 1e-12);
        // round trip back to the paper's arms
        let arms = arm_impedances(&g, &o).unwrap();
        for a in arms {
            assert!((a.k - ImpedanceGains::paper().k).amax() < 1e-9);
            assert!((a.m - ImpedanceGains::paper().m).amax() < 1e-9);
        }
    }

    #[test]
    fn refuses_too_low_rotational_stiffness() {
        let g = paper_grasps();
        let mut o = object_impedance(&g, &[ImpedanceGains::paper(); 4]);
        o.k[(5, 5)] = 20.0; // far below 200 * sum |rho|^2 ~ 92
        let e = arm_impedances(&g, &o).unwrap_err();
        assert!(e.to_string().contains("lower than the grasp spread"), "{e}");
        let mut o2 = object_impedance(&g, &[ImpedanceGains::paper(); 4]);
        o2.k[(0, 4)] = 5.0;
        o2.k[(4, 0)] = 5.0;
        assert!(arm_impedances(&g, &o2)
            .unwrap_err()
            .to_string()
            .contains("coupling"));
    }

    proptest! {
        #[test]
        fn round_trip_random_grasps(rho in proptest::array::uniform3(proptest::array::uniform3(-0.5..0.5f64)),
                                    ang in proptest::array::uniform3(-3.0..3.0f64),
                                    kt in 10.0..500.0f64, kr in 1.0..50.0f64) {
            let r = rho.map(Vector3::from);
            // centre the grasp points (no coupling) through a 4th point
            let s: Vector3<f64> = r.iter().sum();
            let grasps = [
                GraspGeometry::new(r[0], nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, ang[0])),
                GraspGeometry::new(r[1], nalgebra::UnitQuaternion::from_euler_angles(0.1, 0.0, ang[1])),
                GraspGeometry::new(r[2], nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.2, ang[2])),
                GraspGeometry::new(-s, nalgebra::UnitQuaternion::identity()),
            ];
            let arm = ImpedanceGains::block_isotropic(3.0, 0.2, 50.0, 2.0, kt, kr);
            let o = object_impedance(&grasps, &[arm; 4]);
            let back = arm_impedances(&grasps, &o).unwrap();
            for b in back {
                prop_assert!((b.k - arm.k).amax() < 1e-8 * kt);
                prop_assert!((b.d - arm.d).amax() < 1e-8 * 50.0);
                prop_assert!((b.m - arm.m).amax() < 1e-8);
            }
            let o2 = object_impedance(&grasps, &back);
            prop_assert!((o2.k - o.k).amax() < 1e-8 * kt);
        }
    }
}

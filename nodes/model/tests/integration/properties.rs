//! Property tests on the arm models and the two-arm tree: M(q) symmetric positive definite,
//! ABA(RNEA(a)) = a, RNEA = M a + nle, nle - g = C(q, v) v from the Christoffel symbols of CRBA's M(q),
//! and the frame Jacobian against finite differences of FK.

use crate::common;

use coop_model::{
    aba, crba, frame_jacobian, frame_placement, gravity_torque, nonlinear_effects, rnea, Data,
    Model,
};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use std::sync::OnceLock;

fn models() -> &'static [(Model, &'static str)] {
    static M: OnceLock<Vec<(Model, &'static str)>> = OnceLock::new();
    M.get_or_init(|| {
        vec![
            (
                Model::from_urdf_file(common::urdf("lwr4plus.urdf")).unwrap(),
                "lwr_ee",
            ),
            (
                Model::from_urdf_file(common::urdf("iiwa7.urdf")).unwrap(),
                "iiwa_ee",
            ),
            (
                Model::from_urdf_file(common::urdf("robot1.urdf")).unwrap(),
                "right_iiwa_ee",
            ),
        ]
    })
}

fn state(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-2.9..2.9f64, n),
        prop::collection::vec(-2.0..2.0f64, n),
        prop::collection::vec(-5.0..5.0f64, n),
    )
}

fn which() -> impl Strategy<Value = usize> {
    0..3usize
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mass_matrix_symmetric_positive_definite(k in which(), s in state(14)) {
        let model = &models()[k].0;
        let n = model.nv();
        let mut data = Data::new(model);
        let m = crba(model, &mut data, &s.0[..n]).clone();
        prop_assert!((&m - m.transpose()).norm() < 1e-14 * m.norm());
        let eig = m.clone().symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {}", eig);
    }

    #[test]
    fn aba_inverts_rnea_and_rnea_is_m_a_plus_nle(k in which(), s in state(14)) {
        let model = &models()[k].0;
        let n = model.nv();
        let (q, v, a) = (&s.0[..n], &s.1[..n], &s.2[..n]);
        let mut data = Data::new(model);
        let tau = rnea(model, &mut data, q, v, a).clone();
        let ddq = aba(model, &mut data, q, v, tau.as_slice()).clone();
        for i in 0..n {
            prop_assert!((ddq[i] - a[i]).abs() < 1e-8 * a[i].abs().max(1.0), "ddq {} vs a {}", ddq[i], a[i]);
        }
        let m = crba(model, &mut data, q).clone();
        let nle = nonlinear_effects(model, &mut data, q, v).clone();
        let expect = &m * DVector::from_column_slice(a) + nle;
        prop_assert!((expect - tau).norm() < 1e-10 * (1.0 + m.norm()));
    }

    #[test]
    fn coriolis_is_consistent_with_crba(k in which(), s in state(14)) {
        let model = &models()[k].0;
        let n = model.nv();
        let (q, v) = (&s.0[..n], &s.1[..n]);
        let mut data = Data::new(model);
        let nle = nonlinear_effects(model, &mut data, q, v).clone();
        let cv: DVector<f64> = nle - gravity_torque(model, &mut data, q);
        // dM/dq_k by central differences
        let h = 1e-6;
        let mut dm = Vec::with_capacity(n);
        for kk in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[kk] += h;
            qm[kk] -= h;
            let mp = crba(model, &mut data, &qp).clone();
            let mmn = crba(model, &mut data, &qm).clone();
            dm.push((mp - mmn) / (2.0 * h));
        }
        // c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) v_j v_k
        for i in 0..n {
            let mut c = 0.0;
            for j in 0..n {
                for kk in 0..n {
                    c += (dm[kk][(i, j)] - 0.5 * dm[i][(j, kk)]) * v[j] * v[kk];
                }
            }
            prop_assert!((c - cv[i]).abs() < 1e-6 * (1.0 + cv[i].abs()), "joint {}: {} vs {}", i, c, cv[i]);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences(k in which(), s in state(14)) {
        let (model, frame) = (&models()[k].0, models()[k].1);
        let n = model.nv();
        let q = &s.0[..n];
        let fid = model.frame_id(frame).unwrap();
        let mut data = Data::new(model);
        let mut jac = DMatrix::zeros(6, n);
        frame_jacobian(model, &mut data, q, fid, &mut jac);
        let h = 1e-6;
        for kk in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[kk] += h;
            qm[kk] -= h;
            coop_model::forward_kinematics(model, &mut data, &qp);
            let fp = frame_placement(model, &data, fid);
            coop_model::forward_kinematics(model, &mut data, &qm);
            let fm = frame_placement(model, &data, fid);
            let dp = (fp.translation.vector - fm.translation.vector) / (2.0 * h);
            // world-frame angular velocity: log(R+ R-^T) / 2h
            let dw = (fp.rotation * fm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for r in 0..3 {
                prop_assert!((jac[(r, kk)] - dp[r]).abs() < 1e-7, "lin J[{},{}] {} vs {}", r, kk, jac[(r, kk)], dp[r]);
                prop_assert!((jac[(r + 3, kk)] - dw[r]).abs() < 1e-7, "ang J[{},{}] {} vs {}", r + 3, kk, jac[(r + 3, kk)], dw[r]);
            }
        }
    }
}

/// Branches of the tree are independent: the left arm's torques do not depend on the right arm's state.
#[test]
fn tree_branches_are_decoupled() {
    let model = &models()[2].0;
    assert_eq!(model.nv(), 14);
    let mut data = Data::new(model);
    let q: Vec<f64> = (0..14).map(|i| 0.1 * i as f64 - 0.5).collect();
    let v: Vec<f64> = (0..14).map(|i| 0.2 - 0.05 * i as f64).collect();
    let a: Vec<f64> = (0..14).map(|i| (i as f64).sin()).collect();
    let t1 = rnea(model, &mut data, &q, &v, &a).clone();
    let mut q2 = q.clone();
    let mut v2 = v.clone();
    for i in 7..14 {
        q2[i] += 0.7;
        v2[i] -= 1.0;
    }
    let t2 = rnea(model, &mut data, &q2, &v2, &a).clone();
    for i in 0..7 {
        assert!((t1[i] - t2[i]).abs() < 1e-12);
    }
    let m = crba(model, &mut data, &q).clone();
    assert!(m.view((0, 7), (7, 7)).norm() == 0.0);
}

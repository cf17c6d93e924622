//! Cross-check against an independent numpy implementation (tests/python/control_reference.py):
//! exact ZOH discretisation of (28) (Taylor scaling-and-squaring there, nalgebra's Pade here) and its
//! spectral radius, grasp matrix (23) with the printed no-squeeze inverse (25), internal/external parts
//! (24)/(26), and the grasp-bias drift (9) along the figure eight.

use coop_control::grasp::{GraspDrift, GraspGeometry};
use coop_control::impedance::{DiscreteImpedance, Discretisation, ImpedanceGains};
use coop_control::object::GraspMatrix;
use coop_control::trajectory::{FigureEight, Trajectory};
use nalgebra::{Isometry3, Matrix6, Vector3, Vector6};
use serde_json::{json, Value};

fn mat(m: &Matrix6<f64>) -> Value {
    json!((0..6)
        .map(|r| (0..6).map(|c| m[(r, c)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

#[test]
fn matches_numpy_reference() {
    // a full (non-diagonal) SPD gain set besides the paper's
    let a = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 * 0.1);
    let full = ImpedanceGains {
        m: a * a.transpose() + Matrix6::identity() * 2.0,
        d: a.transpose() * a * 30.0 + Matrix6::identity() * 40.0,
        k: a * a.transpose() * 300.0 + Matrix6::identity() * 100.0,
    };
    let cases = [(ImpedanceGains::paper(), 0.001), (full, 0.002)];
    let rho = [
        Vector3::new(0.39, -0.24, 0.0),
        Vector3::new(0.39, 0.24, 0.0),
        Vector3::new(-0.39, -0.28, 0.0),
        Vector3::new(-0.39, 0.28, 0.0),
    ];
    let f: [Vector6<f64>; 4] =
        core::array::from_fn(|i| Vector6::from_fn(|r, _| ((i * 6 + r) as f64 * 1.37).sin() * 20.0));
    let traj = FigureEight::paper();
    let truth = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]);
    let biased = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [0.999, 0.0, 0.0, 0.0436]);
    let mut drift = GraspDrift::new(truth, biased, Isometry3::identity());
    let mut drift_rust = vec![];
    let mut p_obj = vec![];
    let h = 0.001;
    let n = (traj.duration() / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        // midpoint twist: exact integral of the object motion up to O(h^2)
        drift.step(&traj.sample(t + h / 2.0).body_twist(), h);
        if (k + 1) % 2500 == 0 {
            let d = drift.drift();
            drift_rust.push(Vector3::new(d[0], d[1], d[2]));
            p_obj.push(traj.sample(t + h).pose.translation.vector);
        }
    }
    let job = json!({
        "impedance": cases.iter().map(|(g, ts)| json!({"m": mat(&g.m), "d": mat(&g.d), "k": mat(&g.k), "ts": ts})).collect::<Vec<_>>(),
        "grasp": {"rho": rho.iter().map(|r| vec![r.x, r.y, r.z]).collect::<Vec<_>>(), "f": f.iter().map(|x| x.as_slice().to_vec()).collect::<Vec<_>>()},
        "drift": {"delta": 2.0 * 0.0436f64.atan2(0.999), "p": p_obj.iter().map(|p| vec![p.x, p.y, p.z]).collect::<Vec<_>>()},
    });
    let r: Value = coop_test_support::python_json("tests/python/control_reference.py", &job);

    for (i, (g, ts)) in cases.iter().enumerate() {
        let d = DiscreteImpedance::new(*g, *ts, Discretisation::ExactZoh).unwrap();
        let phi = &r["impedance"][i]["phi"];
        let gam = &r["impedance"][i]["gamma"];
        for row in 0..12 {
            for c in 0..12 {
                let v = phi[row][c].as_f64().unwrap();
                assert!(
                    (d.transition()[(row, c)] - v).abs() < 1e-11 * (1.0 + v.abs()),
                    "case {i} phi[{row}][{c}]"
                );
            }
            for c in 0..6 {
                let v = gam[row][c].as_f64().unwrap();
                assert!(
                    (d.input_matrix()[(row, c)] - v).abs() < 1e-13 + 1e-10 * v.abs(),
                    "case {i} gamma[{row}][{c}]: {} vs {v}",
                    d.input_matrix()[(row, c)]
                );
            }
        }
        let sr = r["impedance"][i]["spectral_radius"].as_f64().unwrap();
        assert!(
            (d.spectral_radius - sr).abs() < 1e-9,
            "case {i}: {} vs {sr}",
            d.spectral_radius
        );
    }

    let gm = GraspMatrix::new(rho);
    let gg = &r["grasp"]["g_gdag"];
    for row in 0..6 {
        for c in 0..6 {
            let want = if row == c { 1.0 } else { 0.0 };
            assert!((gg[row][c].as_f64().unwrap() - want).abs() < 1e-12);
        }
    }
    let int = gm.internal_wrench(&f);
    let ext = gm.external_wrench(&f);
    for i in 0..4 {
        for k in 0..6 {
            assert!(
                (int[i][k] - r["grasp"]["internal"][6 * i + k].as_f64().unwrap()).abs() < 1e-12
            );
            assert!(
                (ext[i][k] - r["grasp"]["external"][6 * i + k].as_f64().unwrap()).abs() < 1e-12
            );
        }
    }

    for (k, d) in drift_rust.iter().enumerate() {
        let want = &r["drift"][k];
        let w = Vector3::new(
            want[0].as_f64().unwrap(),
            want[1].as_f64().unwrap(),
            want[2].as_f64().unwrap(),
        );
        assert!((d - w).norm() < 1e-7, "sample {k}: {d} vs {w}");
    }
}

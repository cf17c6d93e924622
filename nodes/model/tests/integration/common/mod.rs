//! Shared helpers of the integration tests: paths, the Python venv with Pinocchio, random states.
#![allow(dead_code)]

use coop_model::Model;
pub use coop_test_support::workspace_root;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::Value;
use std::path::PathBuf;

pub fn urdf(name: &str) -> PathBuf {
    workspace_root().join("urdf").join(name)
}

/// Run tests/python/model_pinocchio_ref.py with a JSON request, return its JSON answer.
pub fn pinocchio(request: &Value) -> Value {
    coop_test_support::python_json("tests/python/model_pinocchio_ref.py", request)
}

pub struct State {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub tau: Vec<f64>,
}

/// Random states: q uniform within the limits (or +-pi), v in +-2, a in +-5, tau in +-20.
pub fn random_states(model: &Model, count: usize, seed: u64) -> Vec<State> {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = model.nv();
    (0..count)
        .map(|_| {
            let q = (0..n)
                .map(|i| {
                    let (lo, hi) = (
                        model.lower_position_limits()[i],
                        model.upper_position_limits()[i],
                    );
                    let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
                        (lo, hi)
                    } else {
                        (-3.1, 3.1)
                    };
                    rng.gen_range(lo..hi)
                })
                .collect();
            State {
                q,
                v: (0..n).map(|_| rng.gen_range(-2.0..2.0)).collect(),
                a: (0..n).map(|_| rng.gen_range(-5.0..5.0)).collect(),
                tau: (0..n).map(|_| rng.gen_range(-20.0..20.0)).collect(),
            }
        })
        .collect()
}

pub fn as_vec(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

pub fn as_rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("array of rows")
        .iter()
        .map(as_vec)
        .collect()
}

/// |x - y| <= tol * max(1, |y|) elementwise.
pub fn assert_close(what: &str, x: &[f64], y: &[f64], tol: f64) {
    assert_eq!(
        x.len(),
        y.len(),
        "{what}: length {} vs {}",
        x.len(),
        y.len()
    );
    for (i, (a, b)) in x.iter().zip(y).enumerate() {
        assert!(
            (a - b).abs() <= tol * b.abs().max(1.0),
            "{what}[{i}]: {a} vs reference {b} (diff {:e})",
            (a - b).abs()
        );
    }
}

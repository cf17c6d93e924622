//! coop_model against Pinocchio (independent reference, via the Python venv) at many random states:
//! FK, frame Jacobian, RNEA, CRBA, ABA, gravity and nonlinear effects agree to 1e-9 (relative to
//! max(1, |reference|)). Covers both arm types, an arm chain cut out of robot2.urdf, the full two-arm
//! tree of robot2.urdf, and the `coop-model` binary.

mod common;

use common::*;
use coop_model::{
    aba, crba, frame_jacobian, frame_placement, gravity_torque, nonlinear_effects, rnea, Data,
    Model,
};
use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::process::Command;

const TOL: f64 = 1e-9;
const STATES: usize = 60;

fn compare(model: &Model, urdf_path: &str, frame: &str, root_frame: Option<&str>, seed: u64) {
    let states = random_states(model, STATES, seed);
    let cases: Vec<Value> = states
        .iter()
        .map(|s| json!({"q": s.q, "v": s.v, "a": s.a, "tau": s.tau}))
        .collect();
    let mut req = json!({"urdf": urdf_path, "frame": frame, "joint_names": model.joint_names(), "cases": cases});
    if let Some(r) = root_frame {
        req["root_frame"] = json!(r);
    }
    let reference = pinocchio(&req);
    let refs = reference["cases"].as_array().expect("cases");
    assert_eq!(refs.len(), STATES);
    let fid = model.frame_id(frame).expect("frame");
    let n = model.nv();
    let mut data = Data::new(model);
    let mut jac = DMatrix::zeros(6, n);
    for (k, (s, r)) in states.iter().zip(refs).enumerate() {
        let tag = |what: &str| format!("{urdf_path} {frame} case {k}: {what}");
        frame_jacobian(model, &mut data, &s.q, fid, &mut jac);
        let pose = frame_placement(model, &data, fid);
        let t = pose.translation.vector;
        assert_close(
            &tag("fk translation"),
            t.as_slice(),
            &as_vec(&r["fk"]["translation"]),
            TOL,
        );
        let rot = pose.rotation.to_rotation_matrix();
        for (i, row) in as_rows(&r["fk"]["rotation"]).iter().enumerate() {
            let mine: Vec<f64> = (0..3).map(|j| rot[(i, j)]).collect();
            assert_close(&tag("fk rotation"), &mine, row, TOL);
        }
        for (i, row) in as_rows(&r["jacobian"]).iter().enumerate() {
            let mine: Vec<f64> = jac.row(i).iter().copied().collect();
            assert_close(&tag(&format!("jacobian row {i}")), &mine, row, TOL);
        }
        assert_close(
            &tag("rnea"),
            rnea(model, &mut data, &s.q, &s.v, &s.a).as_slice(),
            &as_vec(&r["rnea"]),
            TOL,
        );
        let m = crba(model, &mut data, &s.q).clone();
        for (i, row) in as_rows(&r["crba"]).iter().enumerate() {
            let mine: Vec<f64> = m.row(i).iter().copied().collect();
            assert_close(&tag(&format!("crba row {i}")), &mine, row, TOL);
        }
        assert_close(
            &tag("aba"),
            aba(model, &mut data, &s.q, &s.v, &s.tau).as_slice(),
            &as_vec(&r["aba"]),
            TOL,
        );
        assert_close(
            &tag("gravity"),
            gravity_torque(model, &mut data, &s.q).as_slice(),
            &as_vec(&r["gravity"]),
            TOL,
        );
        assert_close(
            &tag("nonlinear effects"),
            nonlinear_effects(model, &mut data, &s.q, &s.v).as_slice(),
            &as_vec(&r["nle"]),
            TOL,
        );
    }
}

fn path(name: &str) -> String {
    urdf(name).to_string_lossy().into_owned()
}

#[test]
fn lwr4plus_matches_pinocchio() {
    let p = path("lwr4plus.urdf");
    let model = Model::from_urdf_file(&p).unwrap();
    assert_eq!(model.nv(), 7);
    compare(&model, &p, "lwr_ee", None, 1);
    compare(&model, &p, "lwr_link_4", None, 2);
}

#[test]
fn iiwa7_matches_pinocchio() {
    let p = path("iiwa7.urdf");
    let model = Model::from_urdf_file(&p).unwrap();
    assert_eq!(model.nv(), 7);
    compare(&model, &p, "iiwa_ee", None, 3);
    compare(&model, &p, "iiwa_ft_sensor", None, 4);
}

#[test]
fn robot2_left_arm_chain_matches_pinocchio() {
    let p = path("robot2.urdf");
    let model = Model::from_urdf_chain(&p, "left_lwr_base_link", "left_lwr_ee").unwrap();
    assert_eq!(model.nv(), 7);
    assert!(model
        .joint_names()
        .iter()
        .all(|n| n.starts_with("left_lwr_joint_")));
    // base z points forward: gravity in the arm base frame is along +x of the base (x = -world z)
    assert!(
        (model.gravity() - nalgebra::Vector3::new(9.81, 0.0, 0.0)).norm() < 1e-12,
        "{}",
        model.gravity()
    );
    compare(&model, &p, "left_lwr_ee", Some("left_lwr_base_link"), 5);
}

#[test]
fn robot1_right_arm_chain_from_platform_matches_pinocchio() {
    let p = path("robot1.urdf");
    let model = Model::from_urdf_chain(&p, "base_link", "right_iiwa_ee").unwrap();
    assert_eq!(model.nv(), 7);
    assert!(model
        .joint_names()
        .iter()
        .all(|n| n.starts_with("right_iiwa_joint_")));
    compare(&model, &p, "right_iiwa_ee", None, 6);
}

#[test]
fn robot2_full_tree_matches_pinocchio() {
    let p = path("robot2.urdf");
    let model = Model::from_urdf_file(&p).unwrap();
    assert_eq!(model.nv(), 14);
    compare(&model, &p, "left_lwr_ee", None, 7);
    compare(&model, &p, "right_lwr_ft_sensor", None, 8);
}

#[test]
fn binary_json_matches_pinocchio() {
    let p = path("iiwa7.urdf");
    let model = Model::from_urdf_file(&p).unwrap();
    for (k, s) in random_states(&model, 3, 9).iter().enumerate() {
        let list = |x: &[f64]| {
            x.iter()
                .map(|v| format!("{v:.17e}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let out = Command::new(env!("CARGO_BIN_EXE_coop-model"))
            .args(["--urdf", &p, "--frame", "iiwa_ee"])
            .args([
                "--q",
                &list(&s.q),
                "--v",
                &list(&s.v),
                "--a",
                &list(&s.a),
                "--tau",
                &list(&s.tau),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mine: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        let req = json!({"urdf": p, "frame": "iiwa_ee", "joint_names": model.joint_names(),
                         "cases": [{"q": s.q, "v": s.v, "a": s.a, "tau": s.tau}]});
        let r = &pinocchio(&req)["cases"][0];
        let tag = |w: &str| format!("binary case {k}: {w}");
        assert_close(
            &tag("fk"),
            &as_vec(&mine["fk"]["translation"]),
            &as_vec(&r["fk"]["translation"]),
            TOL,
        );
        let flat = |v: &Value| as_rows(v).concat();
        assert_close(
            &tag("rotation"),
            &flat(&mine["fk"]["rotation"]),
            &flat(&r["fk"]["rotation"]),
            TOL,
        );
        assert_close(
            &tag("jacobian"),
            &flat(&mine["jacobian"]),
            &flat(&r["jacobian"]),
            TOL,
        );
        assert_close(
            &tag("rnea"),
            &as_vec(&mine["rnea_tau"]),
            &as_vec(&r["rnea"]),
            TOL,
        );
        assert_close(
            &tag("aba"),
            &as_vec(&mine["aba_ddq"]),
            &as_vec(&r["aba"]),
            TOL,
        );
        assert_close(
            &tag("mass"),
            &flat(&mine["mass_matrix"]),
            &flat(&r["crba"]),
            TOL,
        );
        assert_close(
            &tag("gravity"),
            &as_vec(&mine["gravity_tau"]),
            &as_vec(&r["gravity"]),
            TOL,
        );
        let names: Vec<String> = mine["joint_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().into())
            .collect();
        assert_eq!(names, model.joint_names());
    }
}

#[test]
fn binary_rejects_bad_input() {
    let bin = env!("CARGO_BIN_EXE_coop-model");
    let p = path("lwr4plus.urdf");
    // missing --q
    let out = Command::new(bin)
        .args(["--urdf", &p, "--frame", "lwr_ee"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("usage"));
    // wrong length
    let out = Command::new(bin)
        .args(["--urdf", &p, "--frame", "lwr_ee", "--q", "0,0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // not a number
    let out = Command::new(bin)
        .args(["--urdf", &p, "--frame", "lwr_ee", "--q", "0,0,x,0,0,0,0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // bad URDF: exit 1 naming the file
    let bad = std::env::temp_dir().join(format!("coop_model_bad_{}.urdf", std::process::id()));
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"></robot>").unwrap();
    let out = Command::new(bin)
        .args(["--urdf", bad.to_str().unwrap(), "--frame", "a", "--q", "0"])
        .output()
        .unwrap();
    std::fs::remove_file(&bad).ok();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(bad.to_str().unwrap()) && err.contains("malformed"),
        "{err}"
    );
}

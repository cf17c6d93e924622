//! coop_model against Pinocchio (independent reference, via the Python venv) at many random states:
//! FK, frame Jacobian, RNEA, CRBA, ABA, gravity and nonlinear effects agree to 1e-9 (relative to
//! max(1, |reference|)). Covers both arm types, an arm chain cut out of robot2.urdf, the full two-arm
//! tree of robot2.urdf, and the `coop-model` binary.

use crate::common;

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

/// A branched tree with prismatic joints, unaligned (and unnormalised) axes, rotated inertials and
/// fixed joints in the middle of branches.
#[test]
fn generic_tree_with_prismatic_and_unaligned_axes_matches_pinocchio() {
    let inertial = |m: f64, xyz: &str, rpy: &str| {
        format!(
            r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{m}"/>
               <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"/></inertial>"#
        )
    };
    let xml = format!(
        r#"<robot name="tree">
        <link name="root">{}</link>
        <link name="slider">{}</link><link name="arm_a">{}</link><link name="arm_b">{}</link>
        <link name="bracket">{}</link><link name="tip_a">{}</link><link name="tip_b"/>
        <joint name="slide" type="prismatic"><parent link="root"/><child link="slider"/>
          <origin xyz="0.1 0.2 0.3" rpy="0.1 -0.2 0.3"/><axis xyz="1 1 0"/>
          <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
        <joint name="ra" type="revolute"><parent link="slider"/><child link="arm_a"/>
          <origin xyz="0 0.1 0.05" rpy="0.5 0 0"/><axis xyz="0.3 -0.4 0.86"/>
          <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
        <joint name="fix" type="fixed"><parent link="slider"/><child link="bracket"/>
          <origin xyz="0.2 -0.1 0" rpy="0 0.4 -0.2"/></joint>
        <joint name="rb" type="revolute"><parent link="bracket"/><child link="arm_b"/>
          <origin xyz="0 0 0.2" rpy="0 0 0.7"/><axis xyz="0 1 0"/>
          <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
        <joint name="pa" type="prismatic"><parent link="arm_a"/><child link="tip_a"/>
          <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 -2"/>
          <limit lower="0" upper="0.3" effort="50" velocity="2"/></joint>
        <joint name="tb" type="fixed"><parent link="arm_b"/><child link="tip_b"/><origin xyz="0.25 0 0"/></joint>
        </robot>"#,
        inertial(3.0, "0 0 0.1", "0 0 0"),
        inertial(2.0, "0.05 0.02 -0.01", "0.2 0.1 0"),
        inertial(1.5, "0.15 0 0.01", "0 0.3 0.1"),
        inertial(1.2, "0.1 0.01 0", "-0.2 0 0.4"),
        inertial(0.8, "0 0.03 0.02", "0 0 0"),
        inertial(0.5, "0 0 -0.05", "0.1 0.2 0.3"),
    );
    let file = std::env::temp_dir().join(format!("coop_model_tree_{}.urdf", std::process::id()));
    std::fs::write(&file, &xml).unwrap();
    let p = file.to_string_lossy().into_owned();
    let model = Model::from_urdf_file(&p).unwrap();
    assert_eq!(model.nv(), 4);
    compare(&model, &p, "tip_a", None, 10);
    compare(&model, &p, "tip_b", None, 11);
    std::fs::remove_file(&file).ok();
}

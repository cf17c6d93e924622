//! coop_world against Pinocchio on the FULL robot URDFs (independent of coop_model's chain extraction):
//! the world poses of every arm's end effector and sensor (platform pose composed with the chain), the
//! initial IK (end effector on the true grasp frame, grasp frame computed by Pinocchio), and the sensor
//! wrench convention (world coupling wrench moved to the sensor frame and origin), for the settled paper
//! world and after 0.3 s of platform motion.

#![allow(clippy::needless_range_loop)] // index-wise comparisons of poses and wrenches

use coop_world::{JointReference, World, WorldConfig};
use nalgebra::{Isometry3, Vector3};
use serde_json::{json, Value};

fn reference(req: &Value) -> Value {
    coop_test_support::python_json("tests/python/world_pinocchio_ref.py", req)
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn assert_pose(tag: &str, mine: &Isometry3<f64>, r: &Value, tol: f64) {
    let t = vec_of(&r["translation"]);
    for k in 0..3 {
        assert!(
            (mine.translation.vector[k] - t[k]).abs() < tol,
            "{tag} translation {k}: {} vs {}",
            mine.translation.vector[k],
            t[k]
        );
    }
    let rot = mine.rotation.to_rotation_matrix();
    for (i, row) in r["rotation"].as_array().unwrap().iter().enumerate() {
        let row = vec_of(row);
        for j in 0..3 {
            assert!(
                (rot[(i, j)] - row[j]).abs() < tol,
                "{tag} rotation ({i},{j}): {} vs {}",
                rot[(i, j)],
                row[j]
            );
        }
    }
}

fn cases(w: &World) -> Value {
    let c = w.config();
    let o = w.object_pose();
    let q = o.rotation.into_inner();
    let cases: Vec<Value> = (0..w.num_arms())
        .map(|i| {
            let a = &c.arms[i];
            let p = w.platform_pose(w.arm_platform(i));
            let g = w.true_grasp(i);
            let gq = g.eta.into_inner();
            json!({
                "urdf": c.arm_urdf(a).unwrap(),
                "joint_names": w.joint_names(i),
                "q": w.true_joint_positions(i),
                "platform": [p.x, p.y, p.z],
                "ee_frame": a.tip_link,
                "sensor_frame": a.sensor_link,
                "object": {"position": o.translation.vector.as_slice(), "wxyz": [q.w, q.i, q.j, q.k]},
                "grasp": {"rho": g.rho.as_slice(), "wxyz": [gq.w, gq.i, gq.j, gq.k]},
                "wrench_world": w.coupling_wrench_world(i).as_slice(),
                "point": w.ee_pose(i).translation.vector.as_slice(),
            })
        })
        .collect();
    json!({ "cases": cases })
}

fn check(w: &World, grasp_tol: f64) {
    let r = reference(&cases(w));
    for (i, rc) in r["cases"].as_array().unwrap().iter().enumerate() {
        assert_pose(&format!("arm {i} ee"), &w.ee_pose(i), &rc["ee"], 1e-10);
        assert_pose(
            &format!("arm {i} sensor"),
            &w.sensor_pose(i),
            &rc["sensor"],
            1e-10,
        );
        // The end effector sits on the (Pinocchio-computed) true grasp frame up to the spring deflection.
        assert_pose(
            &format!("arm {i} grasp"),
            &w.ee_pose(i),
            &rc["grasp"],
            grasp_tol,
        );
        let ws = vec_of(&rc["wrench_sensor"]);
        let mine = w.sensor_wrench_true(i);
        for k in 0..6 {
            assert!(
                (mine[k] - ws[k]).abs() < 1e-9,
                "arm {i} sensor wrench {k}: {} vs {}",
                mine[k],
                ws[k]
            );
        }
    }
}

#[test]
fn world_kinematics_and_sensor_wrench_match_pinocchio_on_the_full_urdfs() {
    // Unsettled: the IK alone puts each end effector on its grasp frame (1e-9).
    let mut c = WorldConfig::paper_team();
    c.settle_time = 0.0;
    check(&World::new(&c).unwrap(), 1e-9);
    // Settled and moving: end effectors within the spring deflection (mm, a few mrad) of their grasps.
    let mut w = World::new(&WorldConfig::paper_team()).unwrap();
    let refs: Vec<JointReference> = (0..4).map(|i| w.hold_reference(i).clone()).collect();
    for _ in 0..300 {
        w.step(
            &refs,
            &[
                Vector3::new(0.02, 0.01, 0.05),
                Vector3::new(-0.01, 0.0, -0.03),
            ],
        )
        .unwrap();
    }
    check(&w, 1e-2);
}

//! No allocation on the arm node's per-step computation, with the node's own pieces: the joint state mapped
//! onto the model's joint order (`node::parse_joint_state`), the step rings (`steps::StepRing`), one control
//! cycle (`coop_control::arm_step` on the node's `kinematics::ModelKinematics` adapter over
//! urdf/robot2.urdf, as `ArmNode::try_compute` runs it) and the end-effector pose FK of `ee_pose_msg`,
//! 1000 steps after a warm-up, counted by a counting global allocator.
//! Not covered (private to `ArmNode::try_compute`, reported instead): building the JointTrajectory
//! (`joint_names.clone()`: 1 + 7 Strings, `points: vec![..]`, three `to_vec()`s), cloning it for publish
//! (the same again), and `ee_pose_msg`'s `frame_id: self.platform.clone()`: about 27 allocations per step in
//! the node, plus the runtime's publish path.

use coop_arm_node::kinematics::{ModelKinematics, ARM_DOF};
use coop_arm_node::node::parse_joint_state;
use coop_arm_node::steps::StepRing;
use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::kinematics::ArmKinematics;
use coop_model::Model;
use coop_msgs::sensor_msgs::JointState;
use nalgebra::{Isometry3, SVector, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_arm_steps_allocate_nothing() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/robot2.urdf");
    let chain = Model::from_urdf_chain(urdf, "base_link", "right_lwr_ee").unwrap();
    let mut kin = ModelKinematics::new(chain, urdf, "base_link", "right_lwr_ee").unwrap();
    let names = kin.joint_names().to_vec();
    let grasp = GraspGeometry::from_paper([-0.39, -0.28, 0.0], [1.0, 0.0, 0.0, 0.0]);
    let params = ArmParams::paper(0.001, grasp, 4, kin.limits()).unwrap();
    let q0 = [-1.18, 0.55, 0.23, 1.34, 0.16, 0.8, 0.87];
    let mut state = ArmState::new(&mut kin, SVector::from(q0));
    // the joint state as the sim bridge sends it (reversed order: the node maps it by name)
    let mut js = JointState {
        name: names.iter().rev().cloned().collect(),
        position: q0.iter().rev().copied().collect(),
        velocity: vec![0.0; ARM_DOF],
        effort: vec![0.0; ARM_DOF],
        ..Default::default()
    };
    let mut js_ring = StepRing::<[f64; ARM_DOF], 16>::default();
    let mut wr_ring = StepRing::<Vector6<f64>, 16>::default();
    let mut step = |k: i64, js: &mut JointState, state: &mut ArmState<ARM_DOF>| -> f64 {
        let mut q = [0.0; ARM_DOF];
        parse_joint_state(js, &names, &mut q).unwrap();
        js_ring.insert(k, q);
        let t = k as f64 * 1e-3;
        wr_ring.insert(k, Vector6::new(0.3 * t.sin(), -0.1, -7.8, 0.01, 0.0, 0.0));
        let inputs = ArmInputs {
            q: SVector::from(js_ring.get(k).unwrap()),
            wrench_sensor: wr_ring.get(k).unwrap(),
            sensor_in_ee: Isometry3::translation(0.0, 0.0, -0.05),
            object_twist: Vector6::new(0.02 * t.cos(), 0.02 * t.sin(), 0.0, 0.0, 0.0, 0.0),
            platform_compensation: Vector6::zeros(),
        };
        let out = arm_step(&params, state, &mut kin, &inputs);
        let x = kin.pose(&out.q_r);
        // the world follows the reference: the next joint state is q_r (names reversed as before)
        for (j, v) in out.q_r.iter().rev().enumerate() {
            js.position[j] = *v;
        }
        x.translation.vector.norm() + out.q_r_dot.norm()
    };
    let mut s = 0.0;
    for k in 0..100 {
        s += step(k, &mut js, &mut state);
    }
    let (n, moved) = allocations(|| {
        let mut m = 0.0;
        for k in 100..1100 {
            m += step(k, &mut js, &mut state);
        }
        m
    });
    assert_eq!(n, 0, "{n} allocations in 1000 arm steps");
    assert!(s.is_finite() && moved.is_finite() && moved > 0.0);
    // the reference followed the desired twist: the arm moved
    assert!(js
        .position
        .iter()
        .rev()
        .zip(q0)
        .any(|(a, b)| (a - b).abs() > 1e-4));
}

//! arm_node as a real process over DDS, driven by this test playing the sim bridge in lockstep.

use crate::arm_sim;

use std::time::Duration;

use arm_sim::{ArmSim, StepInputs, Q0, SENSOR, TIP, URDF};
use coop_test_support::runtime::loopback_container;
use coop_test_support::Proc;
use nalgebra::{Vector3, Vector6};

/// Test gains: critically damped (s + 20)^2, so the impedance settles within a few hundred steps.
pub const TEST_GAINS: [&str; 3] = [
    "impedance.mass:=[1.0, 1.0, 1.0, 0.1, 0.1, 0.1]",
    "impedance.damping:=[40.0, 40.0, 40.0, 4.0, 4.0, 4.0]",
    "impedance.stiffness:=[400.0, 400.0, 400.0, 40.0, 40.0, 40.0]",
];

pub fn arm_args(extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "--ros-args",
        "-r",
        "__ns:=/arm1",
        "--params-file",
        "params/arm.yaml",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for p in [
        format!("urdf:={URDF}"),
        format!("tip_link:={TIP}"),
        format!("sensor_link:={SENSOR}"),
        "gravity_compensation:=false".into(),
        "ik.nullspace_gain:=0.0".into(),
    ] {
        a.push("-p".into());
        a.push(p);
    }
    for g in TEST_GAINS.iter().chain(extra) {
        a.push("-p".into());
        a.push(g.to_string());
    }
    a
}

#[test]
fn lockstep_rest_impedance_and_bad_inputs() {
    let domain = 121;
    let args = arm_args(&[]);
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), domain, &argv).spawn();
    assert!(
        arm.wait_for_log("/arm1/arm up", Duration::from_secs(20)),
        "arm_node did not start:\n{}",
        arm.log()
    );
    let mut sim = ArmSim::new(loopback_container(domain));

    // (a) zero wrench, zero twist: the reference stays at q0
    let rest = StepInputs::default();
    let r0 = sim.step(&rest, Duration::from_secs(30)); // discovery
    assert_eq!(r0.header.stamp.sec, 0);
    assert_eq!(r0.header.stamp.nanosec, 0);
    let mut max_dev: f64 = 0.0;
    for _ in 0..200 {
        let r = sim.step(&rest, Duration::from_secs(5));
        let p = &r.points[0];
        for (j, q0) in Q0.iter().enumerate() {
            max_dev = max_dev
                .max((p.positions[j] - q0).abs())
                .max(p.velocities[j].abs());
        }
        assert_eq!(
            r.header.stamp.nanosec as i64,
            ((sim.k - 1) * 1_000_000) % 1_000_000_000
        );
    }
    println!("rest: max |q_r - q0|, |qdot_r| over 201 steps = {max_dev:.3e}");
    assert!(max_dev < 1e-12, "reference moved at rest: {max_dev}");
    // ee_pose of the step: FK of the measured q in the platform frame
    let pose = std::iter::from_fn(|| sim.poses.try_recv())
        .last()
        .expect("ee_pose published");
    assert_eq!(pose.header.frame_id, "platform1");
    let x0 = sim.ee_position();
    assert!(
        (Vector3::new(
            pose.pose.position.x,
            pose.pose.position.y,
            pose.pose.position.z
        ) - x0)
            .norm()
            < 1e-9
    );

    // (b) constant 10 N along base x at the end effector: it yields along +x by f/K = 0.025 m
    let push = StepInputs {
        force_base: Vector3::new(10.0, 0.0, 0.0),
        ..Default::default()
    };
    for _ in 0..700 {
        sim.step(&push, Duration::from_secs(5));
    }
    let dx = sim.ee_position() - x0;
    println!("10 N along x: EE of the reference moved by {dx:?} (f/K = 0.025 m)");
    assert!(
        (dx.x - 0.025).abs() < 2e-4 && dx.y.abs() < 2e-4 && dx.z.abs() < 2e-4,
        "deflection {dx}"
    );

    // (c) bad inputs never produce a reference; they are counted and reported
    let k = sim.k;
    let q = sim.q;
    let mut bad_q = q;
    bad_q[3] = f64::NAN;
    sim.publish_js(sim.joint_state(k, &bad_q)); // NaN joint state
    sim.publish_js(sim.joint_state(k, &q[..6])); // wrong length
    let mut unknown = sim.joint_state(k, &q);
    unknown.name[2] = "no_such_joint".into();
    sim.publish_js(unknown);
    let nan_w = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    sim.publish_wrench(sim.wrench_msg(k, &nan_w)); // NaN wrench
    let got = sim.drain_references(Duration::from_millis(500));
    assert!(
        got.is_empty(),
        "a reference came from bad inputs: {:?}",
        got.iter()
            .map(|r| r.header.stamp.clone())
            .collect::<Vec<_>>()
    );
    assert!(
        arm.wait_for_log("joint_states non-finite 1, wrong length 1, unknown/missing joint names 1; wrench non-finite 1", Duration::from_secs(5)),
        "drop counts not reported:\n{}",
        arm.log()
    );
    // the step completes once valid inputs arrive (the sim's resend)
    let r = sim.step(&push, Duration::from_secs(5));
    assert!(r.points[0].positions.iter().all(|x| x.is_finite()));
    assert!(arm.alive(), "arm_node died:\n{}", arm.log());
    // a resend of the computed step republishes the same reference
    sim.k -= 1;
    sim.q = q;
    sim.publish_step(&push);
    let again = sim
        .wait_reference(k, Duration::from_secs(2))
        .expect("cached reference republished");
    assert_eq!(again.points[0].positions, r.points[0].positions);
}

/// Runs a fresh arm_node on `domain` through `steps` steps of a time-varying push; all references.
fn run_sequence(domain: u16, steps: usize) -> Vec<Vec<f64>> {
    let args = arm_args(&[]);
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), domain, &argv).spawn();
    assert!(
        arm.wait_for_log("/arm1/arm up", Duration::from_secs(20)),
        "{}",
        arm.log()
    );
    let mut sim = ArmSim::new(loopback_container(domain));
    let mut out = vec![];
    for i in 0..steps {
        let s = i as f64 * 1e-3;
        let inp = StepInputs {
            force_base: Vector3::new(8.0 * (7.0 * s).sin(), -3.0, 5.0 * (3.0 * s).cos()),
            twist: Vector6::new(0.02, 0.01 * (2.0 * s).sin(), 0.0, 0.0, 0.0, 0.05),
            compensation: Vector6::new(-0.01, 0.005, 0.0, 0.0, 0.0, -0.02),
        };
        let r = sim.step(&inp, Duration::from_secs(if i == 0 { 30 } else { 5 }));
        let p = &r.points[0];
        out.push(
            p.positions
                .iter()
                .chain(&p.velocities)
                .chain(&p.accelerations)
                .copied()
                .collect(),
        );
    }
    out
}

#[test]
fn lockstep_is_deterministic_across_runs() {
    let a = run_sequence(125, 300);
    let b = run_sequence(126, 300);
    assert_eq!(a.len(), 300);
    let moved = a.last().unwrap()[..7]
        .iter()
        .zip(Q0)
        .map(|(x, q)| (x - q).abs())
        .fold(0.0, f64::max);
    println!("two runs of 300 steps: {} references bit-identical: {}, max |q_r - q0| at the end {moved:.4} rad", a.len(), a == b);
    assert!(moved > 1e-3, "the sequence should move the arm");
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits()),
            "step {k} differs: {x:?} vs {y:?}"
        );
    }
}

#[test]
fn realtime_holds_when_the_desired_twist_is_stale() {
    let domain = 127;
    let args = arm_args(&["mode:=realtime", "stale_timeout:=0.05"]);
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), domain, &argv).spawn();
    assert!(
        arm.wait_for_log("/arm1/arm up", Duration::from_secs(20)),
        "{}",
        arm.log()
    );
    let mut sim = ArmSim::new(loopback_container(domain));
    let moving = StepInputs {
        twist: Vector6::new(0.05, 0.0, 0.0, 0.0, 0.0, 0.0),
        ..Default::default()
    };
    sim.step(&moving, Duration::from_secs(30));
    for _ in 0..20 {
        sim.step(&moving, Duration::from_secs(5));
    }
    // from now on only joint_states + wrench: the twist of step 20 ages
    let mut refs = vec![];
    for _ in 0..100 {
        let k = sim.k;
        let w = sim.sensor_wrench(&Vector3::zeros());
        let q = sim.q;
        sim.publish_js(sim.joint_state(k, &q));
        sim.publish_wrench(sim.wrench_msg(k, &w));
        let r = sim
            .wait_reference(k, Duration::from_secs(5))
            .expect("realtime reference");
        sim.q.copy_from_slice(&r.points[0].positions);
        sim.k += 1;
        refs.push(r.points[0].clone());
    }
    // moving while the twist is fresh (age <= 50 steps), held after
    assert!(
        refs[10].velocities.iter().any(|v| v.abs() > 1e-4),
        "not moving: {:?}",
        refs[10]
    );
    for p in &refs[60..] {
        assert!(
            p.velocities.iter().all(|v| *v == 0.0) && p.positions == refs[60].positions,
            "not held: {p:?}"
        );
    }
    // the hold is reported (throttled: keep the held steps coming until the report is due)
    let t0 = std::time::Instant::now();
    while !arm
        .log()
        .contains("holding the last reference: desired twist is")
    {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "hold not reported:\n{}",
            arm.log()
        );
        let k = sim.k;
        let q = sim.q;
        let w = sim.sensor_wrench(&Vector3::zeros());
        sim.publish_js(sim.joint_state(k, &q));
        sim.publish_wrench(sim.wrench_msg(k, &w));
        let r = sim
            .wait_reference(k, Duration::from_secs(5))
            .expect("realtime reference");
        assert_eq!(r.points[0].positions, refs[60].positions);
        sim.k += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn bad_configuration_exits_2_naming_the_parameter() {
    for (extra, want) in [
        ("urdf:=urdf/no_such_robot.urdf", "no_such_robot.urdf"),
        ("tip_link:=left_lwr_link_3", "the arm node needs 7"),
        (
            "impedance.stiffness:=[0.0, 400.0, 400.0, 40.0, 40.0, 40.0]",
            "K is singular",
        ),
    ] {
        let args = arm_args(&[extra]);
        let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), 128, &argv).spawn();
        let t0 = std::time::Instant::now();
        let st = loop {
            if let Some(st) = arm.child.try_wait().unwrap() {
                break st;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "arm_node kept running with {extra}"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        std::thread::sleep(Duration::from_millis(100));
        let err = arm.log();
        println!("{extra}: exit {:?}: {}", st.code(), err.trim());
        assert_eq!(st.code(), Some(2), "{err}");
        assert!(err.contains(want), "'{want}' missing from: {err}");
    }
}

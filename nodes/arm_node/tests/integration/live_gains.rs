//! A real rclpy peer changes /arm1/arm's impedance.stiffness live through the parameter services while
//! this test drives the arm in lockstep: the new stiffness shows in the next cycles; invalid ones are
//! refused with the reason and the old value stays.

use crate::arm_sim;

use std::time::Duration;

use arm_sim::{ArmSim, StepInputs, SENSOR, TIP, URDF};
use coop_test_support::runtime::loopback_container;
use coop_test_support::{python_peer, Proc};
use nalgebra::Vector3;

#[test]
fn stiffness_set_live_by_rclpy_changes_the_next_cycles() {
    let domain = 122;
    let mut args: Vec<String> = [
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
        "impedance.mass:=[1.0, 1.0, 1.0, 0.1, 0.1, 0.1]".into(),
        "impedance.damping:=[40.0, 40.0, 40.0, 4.0, 4.0, 4.0]".into(),
        "impedance.stiffness:=[400.0, 400.0, 400.0, 40.0, 40.0, 40.0]".into(),
    ] {
        args.push("-p".into());
        args.push(p);
    }
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), domain, &argv).spawn();
    assert!(
        arm.wait_for_log("/arm1/arm up", Duration::from_secs(20)),
        "arm_node did not start:\n{}",
        arm.log()
    );
    let mut sim = ArmSim::new(loopback_container(domain));
    let rest = StepInputs::default();
    sim.step(&rest, Duration::from_secs(30));
    let x0 = sim.ee_position();
    let push = StepInputs {
        force_base: Vector3::new(10.0, 0.0, 0.0),
        ..Default::default()
    };
    for _ in 0..700 {
        sim.step(&push, Duration::from_secs(5));
    }
    let d_before = (sim.ee_position() - x0).x;
    assert!(
        (d_before - 0.025).abs() < 2e-4,
        "K = 400: deflection {d_before}"
    );

    // rclpy: a valid stiffness, then a negative one and a zero one (marginally stable: refused)
    let values = "[[800.0, 800.0, 800.0, 40.0, 40.0, 40.0], [-5.0, 800.0, 800.0, 40.0, 40.0, 40.0], [0.0, 800.0, 800.0, 40.0, 40.0, 40.0], [800.0, 800.0]]";
    let r = python_peer(
        domain,
        "nodes_ctl_params.py",
        &[
            "--node",
            "/arm1/arm",
            "--name",
            "impedance.stiffness",
            "--values",
            values,
        ],
        Duration::from_secs(60),
    );
    println!("rclpy: {r}");
    assert_eq!(r["ok"], true, "{r}");
    let sets = r["sets"].as_array().unwrap();
    assert_eq!(sets[0]["successful"], true, "{r}");
    for (i, why) in [
        (1, "not positive semi-definite"),
        (2, "singular"),
        (3, "needs 6 values"),
    ] {
        assert_eq!(sets[i]["successful"], false, "set {i} accepted: {r}");
        let reason = sets[i]["reason"].as_str().unwrap();
        assert!(
            reason.contains(why),
            "set {i}: reason '{reason}' lacks '{why}'"
        );
    }
    let after: Vec<f64> = r["after"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(after, vec![800.0, 800.0, 800.0, 40.0, 40.0, 40.0]);
    assert!(
        arm.wait_for_log(
            "new gains applied from the next step: K [800.0",
            Duration::from_secs(5)
        ),
        "{}",
        arm.log()
    );

    // the next cycles: the deflection falls from f/400 towards f/800
    let mut traj = vec![];
    for _ in 0..700 {
        sim.step(&push, Duration::from_secs(5));
        traj.push((sim.ee_position() - x0).x);
    }
    println!("deflection: before {d_before:.6}, +1 {:.6}, +10 {:.6}, +100 {:.6}, +700 {:.6} (f/K = 0.0125)", traj[0], traj[9], traj[99], traj[699]);
    assert!(
        traj[9] < d_before - 1e-6,
        "no effect 10 cycles after the set: {} vs {d_before}",
        traj[9]
    );
    assert!(
        traj.windows(2).take(100).all(|w| w[1] <= w[0] + 1e-9),
        "deflection not decreasing"
    );
    assert!(
        (traj[699] - 0.0125).abs() < 2e-4,
        "K = 800: deflection {}",
        traj[699]
    );
    assert!(arm.alive());
}

//! Object impedance as the user's parameter (issue 9, item 4) through the real arm_node: the arm takes
//! its block of the desired object impedance (M_o, D_o, K_o) on the team's grasp (`team.rho`), a value
//! below the grasp-spread bound exits 2 at start with the reason, and a live `ros2 param set` (rclpy,
//! the parameter services) to such a value is refused with the reason while the old value stays.

use crate::arm_sim;

use std::time::{Duration, Instant};

use arm_sim::{ArmSim, StepInputs, SENSOR, TIP, URDF};
use coop_test_support::runtime::loopback_container;
use coop_test_support::{python_peer, Proc};
use nalgebra::Vector3;

/// The paper's grasp points (object frame), 3 per arm.
const TEAM_RHO: &str =
    "team.rho:=[0.39, -0.24, 0.0, 0.39, 0.24, 0.0, -0.39, -0.28, 0.0, -0.39, 0.28, 0.0]";

/// Object impedance whose per-arm block (equal shares) is the live-gain test's arm:
/// `M_i = diag(1 I3, 0.1 I3)`, `D_i = diag(40 I3, 4 I3)`, `K_i = diag(400 I3, 40 I3)`.
/// Rotational entries are `4 x_r,i + x_t,i s` with the grasp spread
/// `s = (sum y^2, sum x^2, sum x^2 + y^2) = (0.272, 0.6084, 0.8804) m^2`.
const M_O: &str = "object_impedance.mass:=[4.0, 4.0, 4.0, 0.672, 1.0084, 1.2804]";
const D_O: &str = "object_impedance.damping:=[160.0, 160.0, 160.0, 26.88, 40.336, 51.216]";
const K_O: &str = "object_impedance.stiffness:=[1600.0, 1600.0, 1600.0, 268.8, 403.36, 512.16]";

fn arm_args(extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "--ros-args",
        "-r",
        "__ns:=/arm1", // the harness's topics; arm_id 4 picks the grasp in team.rho
        "--params-file",
        "params/arm.yaml",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let fixed = [
        format!("urdf:={URDF}"),
        format!("tip_link:={TIP}"),
        format!("sensor_link:={SENSOR}"),
        "arm_id:=4".into(),
        "gravity_compensation:=false".into(),
        "ik.nullspace_gain:=0.0".into(),
        "object_impedance.enabled:=true".into(),
        TEAM_RHO.into(),
        M_O.into(),
        D_O.into(),
    ];
    for p in fixed
        .iter()
        .map(|s| s.as_str())
        .chain(extra.iter().copied())
    {
        args.push("-p".into());
        args.push(p.into());
    }
    args
}

#[test]
fn an_object_stiffness_below_the_grasp_spread_exits_2_with_the_bound() {
    // rotational stiffness about z 50 N m/rad: the four 400 N/m arms already give 352.16 about z
    let args =
        arm_args(&["object_impedance.stiffness:=[1600.0, 1600.0, 1600.0, 268.8, 403.36, 50.0]"]);
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), 43, &argv).spawn();
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = arm.child.try_wait().expect("try_wait") {
            break st;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "arm_node did not exit:\n{}",
            arm.log()
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    // the stderr reader thread may still be draining the pipe
    assert!(
        arm.wait_for_log("352.16", Duration::from_secs(10)),
        "{}",
        arm.log()
    );
    let text = arm.log();
    assert_eq!(status.code(), Some(2), "exit {status:?}:\n{text}");
    for want in [
        "object_impedance.stiffness",
        "arm 4",
        "requested 50.0000",
        "352.1600",
    ] {
        assert!(text.contains(want), "stderr lacks '{want}':\n{text}");
    }
}

#[test]
fn the_arm_realises_its_block_of_the_object_impedance_and_refuses_a_live_value_below_the_spread() {
    let domain = 44;
    let args = arm_args(&[
        K_O,
        // ignored with the object impedance on
        "impedance.stiffness:=[50.0, 50.0, 50.0, 5.0, 5.0, 5.0]",
    ]);
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let mut arm = Proc::node(env!("CARGO_BIN_EXE_arm_node"), domain, &argv).spawn();
    assert!(
        arm.wait_for_log("/arm1/arm up", Duration::from_secs(30)),
        "arm_node did not start:\n{}",
        arm.log()
    );
    let mut sim = ArmSim::new(loopback_container(domain));
    let rest = StepInputs::default();
    sim.step(&rest, Duration::from_secs(30));
    let x0 = sim.ee_position();
    // 10 N on this arm = 40 N on the object shared by the four equal arms: K_o,tt / 4 = 400 N/m
    let push = StepInputs {
        force_base: Vector3::new(10.0, 0.0, 0.0),
        ..Default::default()
    };
    for _ in 0..700 {
        sim.step(&push, Duration::from_secs(10));
    }
    let d_before = (sim.ee_position() - x0).x;
    println!("K_o,tt = 1600 N/m: arm deflection {d_before:.6} m (f / (K_o,tt / 4) = 0.025)");
    assert!(
        (d_before - 0.025).abs() < 5e-4,
        "K_o,tt = 1600: deflection {d_before}"
    );

    // rclpy: a doubled object stiffness (per arm 800 N/m, 40 N m/rad), then one below the spread
    // about z (the 800 N/m arms give 704.32 N m/rad), then one of the wrong length
    let values = "[[3200.0, 3200.0, 3200.0, 377.6, 646.72, 864.32], [3200.0, 3200.0, 3200.0, 377.6, 646.72, 50.0], [3200.0, 3200.0]]";
    let r = python_peer(
        domain,
        "nodes_ctl_params.py",
        &[
            "--node",
            "/arm1/arm",
            "--name",
            "object_impedance.stiffness",
            "--values",
            values,
        ],
        Duration::from_secs(90),
    );
    println!("rclpy: {r}");
    assert_eq!(r["ok"], true, "{r}");
    let sets = r["sets"].as_array().unwrap();
    assert_eq!(sets[0]["successful"], true, "{r}");
    for (i, why) in [(1, "704.3200"), (2, "needs 6 values")] {
        assert_eq!(sets[i]["successful"], false, "set {i} accepted: {r}");
        let reason = sets[i]["reason"].as_str().unwrap();
        assert!(
            reason.contains(why) && reason.contains("object_impedance.stiffness"),
            "set {i}: reason '{reason}' lacks '{why}'"
        );
    }
    let after: Vec<f64> = r["after"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(after, vec![3200.0, 3200.0, 3200.0, 377.6, 646.72, 864.32]);
    assert!(
        arm.wait_for_log(
            "new gains applied from the next step: K [800.0",
            Duration::from_secs(10)
        ),
        "{}",
        arm.log()
    );

    // the next cycles: the deflection falls from f/400 towards f/800
    let mut d = 0.0;
    for _ in 0..700 {
        sim.step(&push, Duration::from_secs(10));
        d = (sim.ee_position() - x0).x;
    }
    println!("K_o,tt = 3200 N/m: arm deflection {d:.6} m (f / (K_o,tt / 4) = 0.0125)");
    assert!((d - 0.0125).abs() < 5e-4, "K_o,tt = 3200: deflection {d}");
    assert!(arm.alive());
}

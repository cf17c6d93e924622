//! No allocation on the base coordinator's per-step computation: the platform velocity (31)-(32) from the
//! two end-effector positions and the end-effector compensation (33) (coop_control::base, exactly what
//! `BaseCoordinatorNode::try_compute` calls), 1000 steps after a warm-up, counted by a counting global
//! allocator. The second test counts WHOLE turns of `BaseCoordinatorNode` in a container (in-memory
//! delivery): the two arms' ee_pose in loaned messages, the node's turn (poses recycled, cmd_vel and
//! ee_compensation rebuilt in the cached messages and published as loaned copies), the outputs taken
//! and recycled; only turns that published the 1 Hz /diagnostics are excused.

use coop_control::base::{ee_compensation, platform_velocity, BasePotential};
use coop_lockstep::StepClock;
use coop_msgs::builtin_interfaces::Time;
use nalgebra::{Vector3, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

/// Steps of 1 ms.
const MS: StepClock = StepClock::from_nanos(1_000_000);

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_coordinator_steps_allocate_nothing() {
    let v = BasePotential::paper();
    let step = |k: i64| -> (i64, Vector3<f64>, Vector6<f64>) {
        let t = k as f64 * 1e-3;
        let pl = Vector3::new(0.85 + 0.05 * t.sin(), 0.28, 0.2);
        let pr = Vector3::new(0.80, -0.28 + 0.01 * t.cos(), 0.2);
        let u = platform_velocity(&v, &pl, &pr);
        let stamp = Time::from_nanos(k * 1_000_000);
        (MS.step_of_time(&stamp), u, ee_compensation(&u))
    };
    for k in 0..100 {
        step(k);
    }
    let (n, last) = allocations(|| {
        let mut last = (0, Vector3::zeros(), Vector6::zeros());
        for k in 100..1100 {
            last = step(k);
            assert_eq!(last.0, k);
        }
        last
    });
    assert_eq!(n, 0, "{n} allocations in 1000 coordinator steps");
    // (33) is the negated platform velocity, and the grasps ahead of d_x drive the platform forward
    assert_eq!(last.2[0], -last.1.x);
    assert!(last.1.x > 0.0);
}

#[test]
fn a_thousand_whole_coordinator_turns_allocate_nothing() {
    use coop_base_coordinator_node::{declare, BaseCoordinatorNode, DEFAULT_NAME};
    use coop_msgs::diagnostic_msgs::DiagnosticArray;
    use coop_msgs::geometry_msgs::{PoseStamped, TwistStamped};
    use coop_runtime::executor::{Spin, Turn};
    use coop_runtime::{qos, Subscription};
    use std::time::Instant;

    // params/base_coordinator.yaml for this node only (its '/**' section would reach the peers too)
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let yaml = std::fs::read_to_string(format!("{root}/params/base_coordinator.yaml"))
        .unwrap()
        .replace("/**:", "/platform1/base_coordinator:");
    let dir = std::env::temp_dir().join(format!("coord_alloc_turn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("coord.yaml");
    std::fs::write(&params, yaml).unwrap();
    let argv = [
        "--ros-args",
        "-r",
        "__ns:=/platform1",
        "--params-file",
        params.to_str().unwrap(),
    ];
    // Fixed ROS domain 26 (one container, in-memory delivery; no peers expected).
    let c = coop_test_support::runtime::loopback(26).args(&argv).build();
    let peers = c.node("peers").build().unwrap();
    let rel = qos::reliable_state();
    let poses: Vec<coop_runtime::Publisher<PoseStamped>> = ["arm1", "arm2"]
        .iter()
        .map(|a| {
            peers
                .publisher(&coop_graph::topics::ee_pose(a), rel.clone())
                .unwrap()
        })
        .collect();
    let cmd: Subscription<TwistStamped> = peers
        .subscription(&coop_graph::topics::cmd_vel("platform1"), rel.clone())
        .unwrap();
    let comp: Subscription<TwistStamped> = peers
        .subscription(
            &coop_graph::topics::ee_compensation("platform1"),
            rel.clone(),
        )
        .unwrap();
    let diag: Subscription<DiagnosticArray> = peers
        .subscription(coop_graph::topics::DIAGNOSTICS, rel)
        .unwrap();
    let mut node =
        BaseCoordinatorNode::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let (mut last_cmd, mut last_k, mut n_comp, mut n_diag) = (0.0, -1i64, 0u64, 0u64);
    let mut step = |node: &mut BaseCoordinatorNode, k: i64| {
        let t = k as f64 * 1e-3;
        for (i, p) in poses.iter().enumerate() {
            let mut m = p.loan();
            m.header.stamp = Time::from_nanos(k * 1_000_000);
            m.header.frame_id.clear();
            m.header.frame_id.push_str("platform1");
            m.pose.position.x = 0.85 + 0.05 * t.sin();
            m.pose.position.y = if i == 0 { 0.28 } else { -0.28 };
            m.pose.position.z = 0.2;
            m.pose.orientation = Default::default();
            m.pose.orientation.w = 1.0;
            p.publish(m).unwrap();
        }
        let turn = node.spin_once(Instant::now()).unwrap();
        while let Some(m) = cmd.try_recv() {
            last_k = MS.step_of_time(&m.header.stamp);
            last_cmd = m.twist.linear.x;
            cmd.recycle(m);
        }
        while let Some(m) = comp.try_recv() {
            n_comp += 1;
            comp.recycle(m);
        }
        let before = n_diag;
        while let Some(m) = diag.try_recv() {
            n_diag += 1;
            diag.recycle(m);
        }
        (turn, last_k, n_diag > before)
    };
    for k in 0..200 {
        assert_eq!(step(&mut node, k).0, Turn::Busy);
    }
    let (mut total, mut excused, mut allocating) = (0, 0, vec![]);
    for k in 200..1200 {
        let (n, (turn, got, diag_turn)) = allocations(|| step(&mut node, k));
        assert_eq!(turn, Turn::Busy);
        assert_eq!(got, k, "step {k} computed in its turn");
        total += n;
        if diag_turn {
            excused += 1;
        } else if n > 0 {
            allocating.push((k, n));
        }
    }
    println!(
        "coordinator: {total} allocations in 1000 whole turns ({excused} excused diagnostics turns); allocating turns: {}",
        allocating.len()
    );
    assert!(
        allocating.is_empty(),
        "turns that allocated (step, allocations): {:?}",
        &allocating[..allocating.len().min(20)]
    );
    assert_eq!(n_comp, 1200, "one compensation per step");
    // the grasps ahead of d_x drive the platform forward
    assert!(last_cmd > 0.0);
    c.close(std::time::Duration::from_millis(10));
}

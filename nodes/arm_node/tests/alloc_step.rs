//! No allocation on the arm node's per-step computation, with the node's own pieces: the joint state mapped
//! onto the model's joint order (`inputs::parse_joint_state`), the step rings (`coop_lockstep::StepRing`), one control
//! cycle (`coop_control::arm_step` on the node's `kinematics::ModelKinematics` adapter over
//! urdf/robot2.urdf, as `compute::Control::step` runs it) and the end-effector pose FK of `ee_pose`,
//! 1000 steps after a warm-up, counted by a counting global allocator.
//! The second test counts WHOLE turns of `ArmNode` in a container (in-memory delivery): a scripted sim
//! bridge and coordinator publish a step's inputs (loaned messages), the node's turn receives them
//! (recycled), computes the step and publishes the reference and ee_pose (built in place / loaned), and the
//! peer takes the outputs (recycled). Only turns in which the node published its 1 Hz /diagnostics are
//! excused.

use coop_arm_node::inputs::parse_joint_state;
use coop_arm_node::kinematics::{ModelKinematics, ARM_DOF};
use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::kinematics::ArmKinematics;
use coop_lockstep::StepRing;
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

/// The arm node's peers in its container: they publish each step's inputs in loaned messages and
/// take (recycle) its outputs.
struct Peers {
    _node: coop_runtime::NodeHandle,
    js: coop_runtime::Publisher<JointState>,
    wr: coop_runtime::Publisher<coop_msgs::geometry_msgs::WrenchStamped>,
    tw: coop_runtime::Publisher<coop_msgs::geometry_msgs::TwistStamped>,
    comp: coop_runtime::Publisher<coop_msgs::geometry_msgs::TwistStamped>,
    refs: coop_runtime::Subscription<coop_msgs::trajectory_msgs::JointTrajectory>,
    poses: coop_runtime::Subscription<coop_msgs::geometry_msgs::PoseStamped>,
    diag: coop_runtime::Subscription<coop_msgs::diagnostic_msgs::DiagnosticArray>,
    /// With the options: the internal-wrench node's output (step k-1 with step k's inputs) and the
    /// arm's grasp estimates.
    team: Option<coop_runtime::Publisher<coop_msgs::msg::InternalWrenchArray>>,
    estimates: Option<coop_runtime::Subscription<coop_msgs::msg::GraspEstimate>>,
    estimates_seen: u64,
    names: Vec<String>,
    q: [f64; ARM_DOF],
    /// Step of the last reference received.
    last_ref: i64,
    poses_seen: u64,
    diagnostics: u64,
}

impl Peers {
    /// Publishes step k's joint state (q = the last reference: perfect tracking), wrench, desired twist
    /// and compensation(k - 1).
    fn send(&mut self, k: i64) {
        use coop_msgs::builtin_interfaces::Time;
        let stamp = Time::from_nanos(k * 1_000_000);
        let mut js = self.js.loan();
        js.header.stamp = stamp.clone();
        js.header.frame_id.clear();
        js.name.clone_from(&self.names);
        js.position.clear();
        js.position.extend_from_slice(&self.q);
        js.velocity.clear();
        js.effort.clear();
        self.js.publish(js).unwrap();
        let mut w = self.wr.loan();
        w.header.stamp = stamp.clone();
        w.header.frame_id.clear();
        w.wrench.force.x = 0.0;
        w.wrench.force.y = 0.0;
        w.wrench.force.z = 0.5;
        w.wrench.torque.x = 0.0;
        w.wrench.torque.y = 0.0;
        w.wrench.torque.z = 0.0;
        self.wr.publish(w).unwrap();
        let t = k as f64 * 1e-3;
        let mut tw = self.tw.loan();
        tw.header.stamp = stamp.clone();
        tw.header.frame_id.clear();
        tw.twist.linear.x = 0.02 * t.cos();
        tw.twist.linear.y = 0.02 * t.sin();
        tw.twist.linear.z = 0.0;
        tw.twist.angular.x = 0.0;
        tw.twist.angular.y = 0.0;
        tw.twist.angular.z = 0.0;
        self.tw.publish(tw).unwrap();
        if let (Some(team), true) = (&self.team, k > 0) {
            // the net object wrench of step k-1: the object's weight shared by the four arms
            let mut m = team.loan();
            m.header.stamp = Time::from_nanos((k - 1) * 1_000_000);
            m.header.frame_id.clear();
            m.arms.resize_with(4, Default::default);
            for (j, a) in m.arms.iter_mut().enumerate() {
                a.header.stamp = Time::from_nanos((k - 1) * 1_000_000);
                a.arm_id = j as u32 + 1;
                a.measured.force.x = 0.0;
                a.measured.force.y = 0.1 * (t * (j + 1) as f64).sin();
                a.measured.force.z = -7.85;
                a.measured.torque = Default::default();
            }
            team.publish(m).unwrap();
        }
        if k > 0 {
            let mut c = self.comp.loan();
            c.header.stamp = Time::from_nanos((k - 1) * 1_000_000);
            c.header.frame_id.clear();
            c.twist = Default::default();
            self.comp.publish(c).unwrap();
        }
    }

    /// Takes every output of the node (recycled).
    fn take(&mut self) {
        while let Some(r) = self.refs.try_recv() {
            let st = &r.header.stamp;
            self.last_ref = (st.sec as i64 * 1_000_000_000 + st.nanosec as i64) / 1_000_000;
            self.q.copy_from_slice(&r.points[0].positions);
            self.refs.recycle(r);
        }
        while let Some(p) = self.poses.try_recv() {
            self.poses_seen += 1;
            self.poses.recycle(p);
        }
        while let Some(d) = self.diag.try_recv() {
            self.diagnostics += 1;
            self.diag.recycle(d);
        }
        if let Some(e) = &self.estimates {
            while let Some(m) = e.try_recv() {
                self.estimates_seen += 1;
                e.recycle(m);
            }
        }
    }
}

fn whole_turns(options: bool, domain: u16) {
    use coop_arm_node::{declare, ArmNode, DEFAULT_NAME};
    use coop_runtime::executor::{Spin, Turn};
    use coop_runtime::qos;
    use std::time::Instant;

    // params/arm.yaml for this node only (its '/**' section would also reach the peers' node), on
    // robot2's left arm
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let yaml = std::fs::read_to_string(format!("{root}/params/arm.yaml"))
        .unwrap()
        .replace("/**:", "/arm1/arm:")
        .replace("urdf/robot1.urdf", &format!("{root}/urdf/robot2.urdf"))
        .replace("left_iiwa_", "left_lwr_");
    // the issue-9 options on: internal-force feedback and grasp estimation (this arm estimating, arm 2
    // the named reference), fed by /object/internal_wrench
    let dir = std::env::temp_dir().join(format!("arm_alloc_turn_{}_{options}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("arm.yaml");
    std::fs::write(&params, yaml).unwrap();
    let mut args = vec![
        "--ros-args".to_string(),
        "-r".into(),
        "__ns:=/arm1".into(),
        "--params-file".into(),
        params.to_str().unwrap().to_string(),
    ];
    if options {
        // the issue-9 options on, in a file of their own after the role defaults: internal-force
        // feedback and grasp estimation (this arm estimating, arm 2 the named reference), fed by
        // /object/internal_wrench
        let extra = dir.join("options.yaml");
        std::fs::write(
            &extra,
            "/arm1/arm:\n  ros__parameters:\n    team:\n      rho: [0.39, -0.24, 0.0, 0.39, 0.24, 0.0, -0.39, -0.28, 0.0, -0.39, 0.28, 0.0]\n    \
             internal_force_feedback: {enabled: true, gain: 2.0, max_translation: 0.1, max_rotation: 0.0}\n    \
             grasp_estimation: {enabled: true, reference_arm: false, reference_arm_id: 2, \
             dead_zone_force: 0.3, washout_time_constant: 10.0, publish_every: 10}\n",
        )
        .unwrap();
        args.extend(["--params-file".into(), extra.to_str().unwrap().to_string()]);
    }
    let argv: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    // Fixed ROS domain (one container, in-memory delivery; no peers expected).
    let c = coop_test_support::runtime::loopback(domain)
        .args(&argv)
        .build();
    let node = c.node("peers").build().unwrap();
    let rel = qos::reliable_state();
    let q0 = [0.2, 0.7, -0.1, -1.3, 0.2, 0.9, 0.1];
    let mut peers = Peers {
        js: node.publisher("/arm1/joint_states", rel.clone()).unwrap(),
        wr: node.publisher("/arm1/wrench", rel.clone()).unwrap(),
        tw: node
            .publisher(coop_graph::topics::OBJECT_DESIRED_TWIST, rel.clone())
            .unwrap(),
        comp: node
            .publisher(
                &coop_graph::topics::ee_compensation("platform1"),
                rel.clone(),
            )
            .unwrap(),
        refs: node
            .subscription("/arm1/joint_reference", rel.clone())
            .unwrap(),
        poses: node.subscription("/arm1/ee_pose", rel.clone()).unwrap(),
        diag: node
            .subscription(coop_graph::topics::DIAGNOSTICS, rel)
            .unwrap(),
        team: options.then(|| {
            node.publisher(
                coop_graph::topics::OBJECT_INTERNAL_WRENCH,
                qos::reliable_state(),
            )
            .unwrap()
        }),
        estimates: options.then(|| {
            node.subscription("/arm1/grasp_estimate", qos::reliable_state())
                .unwrap()
        }),
        estimates_seen: 0,
        names: (1..=7).map(|i| format!("left_lwr_joint_{i}")).collect(),
        q: q0,
        last_ref: -1,
        poses_seen: 0,
        diagnostics: 0,
        _node: node,
    };
    let mut arm = ArmNode::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let mut k = 0;
    // one step: the peers' inputs, the arm's turn, the peers take the outputs
    let mut step = |arm: &mut ArmNode, peers: &mut Peers| {
        peers.send(k);
        let t = arm.spin_once(Instant::now()).unwrap();
        peers.take();
        k += 1;
        t
    };
    for _ in 0..200 {
        assert_eq!(step(&mut arm, &mut peers), Turn::Busy);
    }
    assert_eq!(peers.last_ref, 199, "the warm-up computed every step");
    let mut allocating = vec![];
    let mut excused = 0;
    let mut total = 0;
    let diag_start = peers.diagnostics;
    for _ in 0..1000 {
        let before = peers.diagnostics;
        let (n, t) = allocations(|| step(&mut arm, &mut peers));
        assert_eq!(t, Turn::Busy, "every turn computes a step");
        total += n;
        if peers.diagnostics > before {
            excused += 1;
        } else if n > 0 {
            allocating.push((peers.last_ref, n));
        }
    }
    println!(
        "arm (options {options}): {total} allocations in 1000 whole turns ({excused} excused diagnostics turns); allocating turns: {}",
        allocating.len()
    );
    assert_eq!(peers.last_ref, 1199, "1000 turns computed 1000 steps");
    assert_eq!(peers.poses_seen, 1200, "one ee_pose per step");
    if options {
        // every step had its team input (no patience ran out) and the estimate was published
        assert_eq!(
            peers.estimates_seen,
            120 - 1,
            "a grasp estimate every 10 steps"
        );
    }
    assert!(
        allocating.is_empty(),
        "turns that allocated (step, allocations): {:?}",
        &allocating[..allocating.len().min(20)]
    );
    assert!(excused <= peers.diagnostics - diag_start);
    // the arm followed the desired twist
    assert!(peers.q.iter().zip(q0).any(|(a, b)| (a - b).abs() > 1e-4));
    c.close(std::time::Duration::from_millis(10));
}

#[test]
fn a_thousand_whole_arm_turns_allocate_nothing() {
    // fixed ROS domain 25
    whole_turns(false, 25);
}

#[test]
fn a_thousand_whole_arm_turns_with_the_options_allocate_nothing() {
    // the issue-9 options' turn (the /object/internal_wrench input recycled, the grasp estimate
    // published from a kept message); fixed ROS domain 37
    whole_turns(true, 37);
}

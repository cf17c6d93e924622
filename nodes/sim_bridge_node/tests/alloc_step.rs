//! No allocation on the sim bridge's 1 kHz path: the per-step work of `SimBridge` (world step, the step's
//! output messages filled in place, the summary's reference hash, latency histogram and internal-force
//! tracker) over 1000 steps of the paper's team after a warm-up, counted by a counting global allocator.
//! The second test counts a WHOLE lockstep turn in a container (in-memory delivery): receive the 4 references
//! and 2 cmd_vel (recycled), step, publish every output (loaned copies of the cached outputs), with scripted
//! peers answering with loaned messages.

use std::path::PathBuf;

use coop_sim_bridge_node::outputs::Outputs;
use coop_sim_bridge_node::setup::{self, WorldOverrides};
use coop_world::World;
use nalgebra::Vector3;

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_sim_bridge_steps_allocate_nothing() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let mut cfg = setup::load_world_file(&root.join("params/world_paper.yaml")).unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let arms = s(&["arm1", "arm2", "arm3", "arm4"]);
    let platforms = s(&["platform1", "platform2"]);
    let robots = s(&["robot1", "robot2"]);
    let o = WorldOverrides {
        seed: -1,
        settle_time: 0.1,
        ts: 0.001,
        ..Default::default()
    };
    setup::apply(&mut cfg, &arms, &platforms, &robots, &o).unwrap();
    let mut world = World::new(&cfg).unwrap();
    let mut out = Outputs::new(&mut world, &arms, &platforms, &robots);
    let refs: Vec<_> = (0..arms.len())
        .map(|i| world.hold_reference(i).clone())
        .collect();
    let cmds = vec![Vector3::new(0.01, 0.0, 0.0); platforms.len()];
    let clock = coop_lockstep::StepClock::from_nanos(1_000_000);
    let mut k = 0u64;
    let mut step = |world: &mut World, out: &mut Outputs| {
        world.step(&refs, &cmds).unwrap();
        k += 1;
        out.summary.record_step(k, &refs);
        out.fill(world, k, clock, k.is_multiple_of(10));
        out.summary.latency.published(k);
        out.summary.internal.track(world, k);
        for i in 0..refs.len() {
            out.summary.latency.arrived(i, k as i64);
        }
    };
    for _ in 0..100 {
        step(&mut world, &mut out);
    }
    let (n, ()) = allocations(|| {
        for _ in 0..1000 {
            step(&mut world, &mut out);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 sim bridge steps");
    // the steps did run: the world moved on and every arm's latency was recorded each step
    assert_eq!(out.summary.steps, 1100);
    assert_eq!(out.summary.latency.per_arm[0].count, 1100);
    assert_eq!(out.summary.internal.steps, 1100);
    assert!(world.platform_pose(0).x != cfg.platforms[0].pose[0]);
}

/// The paper team's scripted peers in the bridge's container: every output of a step drained and
/// recycled, each arm answering its joint state with a loaned reference, each platform with a loaned
/// cmd_vel (the arm and coordinator nodes do the same with their loaned messages).
mod turn {
    use coop_lockstep::StepClock;
    use coop_msgs::diagnostic_msgs::DiagnosticArray;
    use coop_msgs::geometry_msgs::{PoseStamped, TwistStamped, WrenchStamped};
    use coop_msgs::msg::TeamStatus;
    use coop_msgs::nav_msgs::Odometry;
    use coop_msgs::rosgraph_msgs::Clock;
    use coop_msgs::sensor_msgs::JointState;
    use coop_msgs::tf2_msgs::TFMessage;
    use coop_msgs::trajectory_msgs::JointTrajectory;
    use coop_runtime::{qos, Container, NodeHandle, Publisher, Subscription};

    pub struct Peers {
        pub _node: NodeHandle,
        pub js: Vec<Subscription<JointState>>,
        pub wrench: Vec<Subscription<WrenchStamped>>,
        pub odom: Vec<Subscription<Odometry>>,
        pub object: Subscription<PoseStamped>,
        pub clock: Subscription<Clock>,
        pub tf: Subscription<TFMessage>,
        pub diag: Subscription<DiagnosticArray>,
        /// The supervisor's part: RUNNING, latched (the world leaves step 0 on it).
        pub _status: Publisher<TeamStatus>,
        pub refs: Vec<Publisher<JointTrajectory>>,
        pub cmds: Vec<Publisher<TwistStamped>>,
        /// Step of the last joint state of arm 1.
        pub step: i64,
        /// /diagnostics messages received.
        pub diagnostics: u64,
    }

    /// The sim bridge's steps of 1 ms.
    const MS: StepClock = StepClock::from_nanos(1_000_000);

    fn drain<T: coop_runtime::Message>(s: &Subscription<T>) -> u64 {
        let mut n = 0;
        while let Some(m) = s.try_recv() {
            s.recycle(m);
            n += 1;
        }
        n
    }

    impl Peers {
        pub fn new(c: &Container, arms: &[String], platforms: &[String]) -> Peers {
            let node = c.node("peers").build().unwrap();
            let rel = qos::reliable_state();
            fn sub<T: coop_runtime::Message>(n: &NodeHandle, t: &str) -> Subscription<T> {
                n.subscription(t, qos::reliable_state()).unwrap()
            }
            Peers {
                js: arms
                    .iter()
                    .map(|a| sub(&node, &coop_graph::topics::joint_states(a)))
                    .collect(),
                wrench: arms
                    .iter()
                    .map(|a| sub(&node, &coop_graph::topics::wrench(a)))
                    .collect(),
                odom: platforms
                    .iter()
                    .map(|p| sub(&node, &coop_graph::topics::odom(p)))
                    .collect(),
                object: sub(&node, coop_graph::topics::OBJECT_POSE),
                clock: sub(&node, coop_graph::topics::CLOCK),
                tf: sub(&node, coop_graph::topics::TF),
                diag: sub(&node, coop_graph::topics::DIAGNOSTICS),
                _status: {
                    let p = node
                        .publisher(coop_graph::topics::TEAM_STATUS, qos::latched())
                        .unwrap();
                    p.publish(TeamStatus {
                        header: coop_msgs::std_msgs::Header {
                            stamp: MS.stamp_of(21),
                            frame_id: String::new(),
                        },
                        state: TeamStatus::RUNNING,
                        reason: String::new(),
                        arm_names: arms.to_vec(),
                        arm_ready: vec![true; arms.len()],
                        arm_fault: vec![false; arms.len()],
                    })
                    .unwrap();
                    p
                },
                refs: arms
                    .iter()
                    .map(|a| {
                        node.publisher(&coop_graph::topics::joint_reference(a), rel.clone())
                            .unwrap()
                    })
                    .collect(),
                cmds: platforms
                    .iter()
                    .map(|p| {
                        node.publisher(&coop_graph::topics::cmd_vel(p), rel.clone())
                            .unwrap()
                    })
                    .collect(),
                step: -1,
                diagnostics: 0,
                _node: node,
            }
        }

        /// Drains every output of the bridge and answers the joint states (loaned messages).
        pub fn answer(&mut self) {
            for (i, s) in self.js.iter().enumerate() {
                while let Some(js) = s.try_recv() {
                    if i == 0 {
                        self.step = MS.step_of(js.header.stamp.sec, js.header.stamp.nanosec);
                    }
                    let mut r = self.refs[i].loan();
                    r.header.clone_from(&js.header);
                    r.joint_names.clone_from(&js.name);
                    r.points.resize_with(1, Default::default);
                    let pt = &mut r.points[0];
                    pt.positions.clear();
                    pt.positions.extend_from_slice(&js.position[..7]);
                    pt.velocities.clear();
                    pt.velocities.resize(7, 0.0);
                    pt.accelerations.clear();
                    pt.accelerations.resize(7, 0.0);
                    pt.effort.clear();
                    self.refs[i].publish(r).unwrap();
                    if i < self.cmds.len() {
                        let mut c = self.cmds[i].loan();
                        c.header.clone_from(&js.header);
                        c.twist.linear.x = 0.01;
                        self.cmds[i].publish(c).unwrap();
                    }
                    s.recycle(js);
                }
            }
            for s in &self.wrench {
                drain(s);
            }
            for s in &self.odom {
                drain(s);
            }
            drain(&self.object);
            drain(&self.clock);
            drain(&self.tf);
            self.diagnostics += drain(&self.diag);
        }
    }
}

#[test]
fn a_thousand_whole_lockstep_turns_allocate_nothing() {
    use coop_sim_bridge_node::{declare, SimBridge, Spin, Turn, DEFAULT_NAME};
    use std::time::Instant;

    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let dir = std::env::temp_dir().join(format!("simbridge_alloc_turn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("p.yaml");
    std::fs::write(
        &params,
        format!(
            "/sim_bridge:\n  ros__parameters:\n    world_file: {}\n    mode: lockstep\n    settle_time: 0.1\n    resend_timeout: 30.0\n    linger: 0.0\n",
            root.join("params/world_paper.yaml").display()
        ),
    )
    .unwrap();
    // Fixed ROS domain 56 (one container, in-memory delivery; no peers expected).
    let c = coop_test_support::runtime::loopback(56)
        .args(&["--ros-args", "--params-file", params.to_str().unwrap()])
        .build();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut peers = turn::Peers::new(
        &c,
        &s(&["arm1", "arm2", "arm3", "arm4"]),
        &s(&["platform1", "platform2"]),
    );
    let mut bridge = SimBridge::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    // One step = the bridge's turn (receives 4 references + 2 cmd_vel, steps the world, publishes every
    // output of the next step) + the peers' answers.
    let step = |bridge: &mut SimBridge, peers: &mut turn::Peers| {
        let t = bridge.spin_once(Instant::now()).unwrap();
        peers.answer();
        t
    };
    assert_eq!(step(&mut bridge, &mut peers), Turn::Busy);
    for _ in 0..1100 {
        assert_eq!(step(&mut bridge, &mut peers), Turn::Busy);
    }
    let start = peers.step;
    assert!(start >= 1100, "the warm-up stepped: at step {start}");
    // Per turn: allowed to allocate only where the bridge logs (its progress line every simulated second)
    // or publishes its 1 Hz (wall clock) /diagnostics; every other turn allocates nothing.
    let mut zero = 0;
    let mut logged_turns = 0;
    let diag_start = peers.diagnostics;
    let mut allocating = vec![];
    for _ in 0..1000 {
        let diag_before = peers.diagnostics;
        let (n, t) = allocations(|| step(&mut bridge, &mut peers));
        assert_eq!(t, Turn::Busy, "every turn steps (its inputs are all there)");
        let k = peers.step;
        let logged = k % 1000 == 0 || peers.diagnostics > diag_before;
        if logged {
            logged_turns += 1;
        }
        if n == 0 {
            zero += 1;
        } else if !logged {
            allocating.push((k, n));
        }
    }
    assert_eq!(peers.step, start + 1000, "1000 turns stepped 1000 times");
    assert!(
        allocating.is_empty(),
        "turns that allocated (step, allocations): {allocating:?}"
    );
    // the excused turns are the 1 Hz ones only: one progress line (steps ..000) and each diagnostics message
    assert!(
        logged_turns <= 1 + (peers.diagnostics - diag_start),
        "{logged_turns} excused turns"
    );
    assert!(
        zero >= 1000 - logged_turns,
        "{zero} turns without allocation"
    );
    let summary = bridge.finish(Ok(())).unwrap();
    assert_eq!(summary.steps as i64, peers.step);
    assert_eq!(summary.resends, 0);
    c.close(std::time::Duration::from_millis(10));
}

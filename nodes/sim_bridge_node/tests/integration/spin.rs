//! The bridge as a sequence of non-blocking turns (`Spin::spin_once`), driven on ONE thread together with a
//! scripted team (what the one-thread executor of a container does): lockstep waits (`Idle` until the
//! resend/diagnostics deadline) while a step misses inputs and steps as soon as they are there; the run
//! ends `Done` at the duration with the same results as the thread-per-node `run()`; realtime returns
//! `Idle { until: next 1 kHz tick }` on the step grid t0 + (k+1) Ts and steps at that tick.
//! Fixed ROS domains 53, 54 and 55 (one container each, in-memory delivery; no peers expected).

use std::time::{Duration, Instant};

use coop_lockstep::StepClock;
use coop_msgs::geometry_msgs::TwistStamped;
use coop_msgs::msg::TeamStatus;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::{qos, Container, NodeHandle, Publisher, Subscription};
use coop_sim_bridge_node::summary::Summary;
use coop_sim_bridge_node::{declare, SimBridge, Spin, Turn, DEFAULT_NAME};
use coop_supervisor_node::Supervisor;

/// The sim bridge's steps of 1 ms.
const MS: StepClock = StepClock::from_nanos(1_000_000);

use coop_test_support::workspace_root as root;

fn header(k: u64) -> Header {
    Header {
        stamp: MS.stamp_of(k as i64),
        frame_id: String::new(),
    }
}

/// A container with the sim bridge's parameters (`extra` appended) and the supervisor's (`supervisor`
/// appended): the tests run both, the supervisor's turns beside the bridge's (the team's status owner). No
/// internal wrench node runs here: the supervisor's force limit is off.
fn container(name: &str, domain: u16, extra: &str, supervisor: &str) -> Container {
    let dir = std::env::temp_dir().join(format!("simbridge_spin_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("p.yaml");
    let world = root().join("params/world_2arms.yaml");
    std::fs::write(
        &params,
        format!(
            "/sim_bridge:\n  ros__parameters:\n    world_file: {}\n    team:\n      arms: [arm1, arm2]\n      platforms: [platform1]\n      robots: [robot1]\n    settle_time: 0.05\n    linger: 0.0\n    tf_every: 5\n{extra}/supervisor:\n  ros__parameters:\n    team:\n      arms: [arm1, arm2]\n      platforms: [platform1]\n    start_delay: 0.0\n    stale_stop_timeout: 3600.0\n    internal_force_limit: 0.0\n    internal_torque_limit: 0.0\n{supervisor}",
            world.display()
        ),
    )
    .unwrap();
    coop_test_support::runtime::loopback(domain)
        .args(&["--ros-args", "--params-file", params.to_str().unwrap()])
        .build()
}

/// A scripted team: answers every joint state of arm i with a reference of the same step (its measured
/// positions), arm 1's with the platform's cmd_vel.
struct Team {
    _node: NodeHandle,
    js: Vec<Subscription<JointState>>,
    status: Subscription<TeamStatus>,
    refs: Vec<Publisher<JointTrajectory>>,
    cmd: Publisher<TwistStamped>,
    answered: u64,
}

impl Team {
    fn new(c: &Container) -> Team {
        let node = c.node("team").build().unwrap();
        let rel = qos::reliable_state();
        let arms = ["arm1", "arm2"];
        Team {
            js: arms
                .iter()
                .map(|a| {
                    node.subscription(&format!("/{a}/joint_states"), rel.clone())
                        .unwrap()
                })
                .collect(),
            status: node
                .subscription(
                    "/team/status",
                    qos::latched().history(qos::History::KeepLast { depth: 10 }),
                )
                .unwrap(),
            refs: arms
                .iter()
                .map(|a| {
                    node.publisher(&format!("/{a}/joint_reference"), rel.clone())
                        .unwrap()
                })
                .collect(),
            cmd: node.publisher("/platform1/cmd_vel", rel.clone()).unwrap(),
            answered: 0,
            _node: node,
        }
    }

    fn answer(&mut self, i: usize, m: &JointState) {
        let k = MS.step_of(m.header.stamp.sec, m.header.stamp.nanosec) as u64;
        self.refs[i]
            .publish(JointTrajectory {
                header: header(k),
                joint_names: m.name.clone(),
                points: vec![JointTrajectoryPoint {
                    positions: m.position[..7].to_vec(),
                    velocities: vec![0.0; 7],
                    accelerations: vec![0.0; 7],
                    ..Default::default()
                }],
            })
            .unwrap();
        if i == 0 {
            self.cmd
                .publish(TwistStamped {
                    header: header(k),
                    twist: coop_msgs::geometry_msgs::Twist {
                        linear: coop_msgs::geometry_msgs::Vector3 {
                            x: 0.01,
                            ..Default::default()
                        },
                        ..Default::default()
                    },
                })
                .unwrap();
        }
        self.answered += 1;
    }

    /// Answers every queued joint state (never blocks); the number answered.
    fn answer_queued(&mut self) -> usize {
        let mut n = 0;
        for i in 0..self.js.len() {
            while let Some(m) = self.js[i].try_recv() {
                self.answer(i, &m);
                n += 1;
            }
        }
        n
    }

    fn states(&self) -> Vec<u8> {
        let mut v = vec![];
        while let Some(s) = self.status.try_recv() {
            v.push(s.state);
        }
        v
    }
}

const LOCKSTEP: &str = "    mode: lockstep\n    duration: 0.03\n    resend_timeout: 30.0\n";
const LOCKSTEP_SUPERVISOR: &str = "    mode: lockstep\n    duration: 0.03\n";

/// The team's supervisor in the test's container (stepped by the test).
fn supervisor(c: &Container) -> Supervisor {
    Supervisor::new(
        coop_supervisor_node::declare(c.node(coop_supervisor_node::DEFAULT_NAME))
            .build()
            .unwrap(),
    )
    .unwrap()
}

#[test]
fn lockstep_turns_on_one_thread_wait_step_and_end_as_the_threaded_run() {
    let c = container("lockstep", 53, LOCKSTEP, LOCKSTEP_SUPERVISOR);
    let mut team = Team::new(&c);
    let mut sup = supervisor(&c);
    let mut bridge = SimBridge::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();

    // first turn: step 0's outputs; the next takes the supervisor's WAITING
    assert_eq!(bridge.spin_once(Instant::now()).unwrap(), Turn::Busy);
    assert_eq!(bridge.spin_once(Instant::now()).unwrap(), Turn::Busy);
    // nobody answered: the bridge waits, until its next deadline (diagnostics within 1 s; the resend is 30 s away)
    let now = Instant::now();
    let turn = bridge.spin_once(now).unwrap();
    let after = Instant::now();
    match turn {
        Turn::Idle { until: Some(u) } => {
            assert!(
                u > now && u <= after + Duration::from_secs(1),
                "{u:?} vs {now:?}"
            );
        }
        t => panic!("waiting for step 0's inputs: {t:?}"),
    }
    assert_eq!(
        team.answer_queued(),
        2,
        "step 0's joint states of both arms"
    );
    // half the inputs: still waiting; the other half: the world steps (Busy)
    let mut turns = 0u64;
    let mut idle = 0u64;
    let summary = loop {
        turns += 1;
        assert!(turns < 100_000, "no end after {turns} turns");
        sup.spin_once(Instant::now()).unwrap();
        match bridge.spin_once(Instant::now()).unwrap() {
            Turn::Done => break bridge.finish(Ok(())).unwrap(),
            Turn::Idle { .. } => idle += 1,
            Turn::Busy => {}
        }
        team.answer_queued();
    };
    sup.spin_once(Instant::now()).unwrap();
    assert_eq!(summary.stop_reason, "duration reached");
    assert_eq!(summary.start_step, 21);
    assert_eq!(summary.steps, 21 + 30);
    assert_eq!(summary.resends, 0);
    assert_eq!(team.answered, 2 * 51, "each step answered once by each arm");
    // every answered step is complete after one turn: the bridge never had to wait again
    assert_eq!(idle, 0, "{turns} turns");
    let mut states = team.states();
    states.dedup(); // the heartbeat repeats the status
    assert_eq!(
        states,
        vec![
            TeamStatus::WAITING,
            TeamStatus::RUNNING,
            TeamStatus::STOPPED
        ]
    );
    c.close(Duration::from_millis(10));

    // the same run on the bridge's own thread (run(): the thread-per-node loop): identical results
    let c2 = container("lockstep_threaded", 54, LOCKSTEP, LOCKSTEP_SUPERVISOR);
    let mut team2 = Team::new(&c2);
    let mut sup2 = supervisor(&c2);
    let bridge2 = SimBridge::new(declare(c2.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let handle = std::thread::spawn(move || bridge2.run());
    let t0 = Instant::now();
    let mut stopped = false;
    while !stopped {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "threaded run did not end"
        );
        for i in 0..team2.js.len() {
            if let Some(m) = team2.js[i].recv_timeout(Duration::from_millis(20)) {
                team2.answer(i, &m);
            }
        }
        sup2.spin_once(Instant::now()).unwrap();
        stopped = team2.states().contains(&TeamStatus::STOPPED);
    }
    let threaded: Summary = handle.join().unwrap().expect("threaded run");
    assert_eq!(threaded.steps, summary.steps);
    assert_eq!(threaded.last_reference_hash, summary.last_reference_hash);
    assert_eq!(threaded.state_hash, summary.state_hash);
    assert_eq!(threaded.final_object_pose, summary.final_object_pose);
    assert_ne!(
        summary.final_platform_poses[0][0], 0.0,
        "the platform moved"
    );
    c2.close(Duration::from_millis(10));
}

#[test]
fn realtime_turns_sleep_until_the_next_tick_and_step_at_it() {
    let c = container(
        "realtime",
        55,
        "    mode: realtime\n    duration: 0.02\n",
        // no settling window (the start gate: the next test): RUNNING at the first references
        "    mode: realtime\n    duration: 0.02\n    start_settling_time: 0.0\n",
    );
    let mut team = Team::new(&c);
    let mut sup = supervisor(&c);
    let mut bridge = SimBridge::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let ts = Duration::from_millis(1);
    let before = Instant::now();
    assert_eq!(bridge.spin_once(before).unwrap(), Turn::Busy);
    let after = Instant::now();
    // the supervisor's WAITING arrives (a turn that takes an input is busy)
    assert_eq!(bridge.spin_once(before).unwrap(), Turn::Busy);
    // step 0 is out; the tick that steps to 1 is 1 ms after the start (t0 lies between before and after)
    let Turn::Idle { until: Some(tick) } = bridge.spin_once(before).unwrap() else {
        panic!("realtime before its first tick must be idle until it");
    };
    assert!(tick >= before + ts && tick <= after + ts);
    // a turn before the tick changes nothing
    assert_eq!(
        bridge.spin_once(tick - Duration::from_micros(1)).unwrap(),
        Turn::Idle { until: Some(tick) }
    );
    let mut tick = tick;
    let mut steps = 0u64;
    let summary = loop {
        assert!(steps < 10_000, "no end after {steps} ticks");
        team.answer_queued();
        sup.spin_once(Instant::now()).unwrap();
        // the executor wakes at the tick: the bridge steps once and publishes the next step
        match bridge.spin_once(tick).unwrap() {
            Turn::Done => break bridge.finish(Ok(())).unwrap(),
            Turn::Busy => steps += 1,
            t => panic!("at its tick the bridge steps: {t:?}"),
        }
        match bridge.spin_once(tick).unwrap() {
            Turn::Idle { until: Some(next) } => {
                // absolute deadlines on the step grid (no drift from when the turn ran)
                assert_eq!(next - tick, ts);
                tick = next;
            }
            t => panic!("after its step the bridge waits for the next tick: {t:?}"),
        }
    };
    assert_eq!(summary.stop_reason, "duration reached");
    assert_eq!(summary.realtime.steps, summary.steps);
    assert_eq!(
        steps + 1,
        summary.steps,
        "one step per tick, the last one ends the run"
    );
    // every reference was there at its tick (the team answered between the turns)
    assert_eq!(summary.realtime.on_time_steps, summary.realtime.steps);
    assert_eq!(summary.realtime.late_refs, 0);
    assert_eq!(summary.start_step, 21);
    c.close(Duration::from_millis(10));
}

/// The realtime start gate (the supervisor's): a team that answers only every other 1 kHz tick (half its
/// references late) is refused with the measured share, and the sim bridge ends the run so (exit code 4)
/// instead of starting; it never goes RUNNING.
#[test]
fn realtime_start_is_refused_when_half_the_references_are_late() {
    let c = container(
        "realtime_refused",
        56,
        "    mode: realtime\n    duration: 5.0\n",
        "    mode: realtime\n    start_settling_time: 0.05\n    start_min_on_time_share: 0.9\n    start_timeout: 0.2\n",
    );
    let mut team = Team::new(&c);
    let mut sup = supervisor(&c);
    let mut bridge = SimBridge::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let start = Instant::now();
    assert_eq!(bridge.spin_once(start).unwrap(), Turn::Busy);
    let mut tick = start + Duration::from_millis(1);
    let mut ticks = 0u64;
    let ended = loop {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no refusal after {ticks} ticks"
        );
        sup.spin_once(Instant::now()).unwrap();
        match bridge.spin_once(tick).unwrap() {
            Turn::Done => break bridge.finish(Ok(())),
            Turn::Busy => ticks += 1,
            Turn::Idle { until } => {
                // between the ticks: the references of the steps so far, after every other tick
                if ticks.is_multiple_of(2) {
                    team.answer_queued();
                }
                tick = until.unwrap_or(tick + Duration::from_millis(1));
            }
        }
    };
    let e = match ended {
        Err(e) => e,
        Ok(s) => panic!(
            "the run was not refused: {} ({:?})",
            s.stop_reason, s.realtime
        ),
    };
    assert_eq!(e.exit_code(), 4, "{e}");
    let why = e.to_string();
    assert!(why.starts_with("refused to start"), "{why}");
    assert!(why.contains("of 50 steps"), "{why}");
    assert!(!team.states().contains(&TeamStatus::RUNNING), "{why}");
    c.close(Duration::from_millis(10));
}

//! The coordinator's fail safe, as a real process over DDS: this test plays the arms (ee_pose per step)
//! and the supervisor (the /team/status heartbeat), then falls silent.
//! - lockstep: the heartbeat stops while the poses go on: cmd_vel ramps down by step to exactly zero;
//! - realtime: the heartbeat and the poses stop (the hardware is gone): the coordinator ramps its
//!   cmd_vel down by wall time on its own and publishes zero.

mod common;
use common::{pose, TS_NS};

use std::time::{Duration, Instant};

use coop_base_coordinator_node::stop::{PlatformStop, StopCause};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{PoseStamped, TwistStamped};
use coop_msgs::msg::TeamStatus;
use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, Container, Publisher, Subscription};
use coop_test_support::runtime::loopback_container;
use coop_test_support::Proc;
use nalgebra::Vector3;

/// The coordinator in `mode` with the fail safe's bound `silence` s.
fn spawn(domain: u16, mode: &str, silence: f64) -> Proc {
    let mode = format!("mode:={mode}");
    let silence = format!("silence_timeout:={silence:?}");
    Proc::node(
        env!("CARGO_BIN_EXE_base_coordinator_node"),
        domain,
        &[
            "--ros-args",
            "-r",
            "__ns:=/platform1",
            "--params-file",
            "params/base_coordinator.yaml",
            "-p",
            &mode,
            "-p",
            &silence,
            "-p",
            "stop.linear_deceleration:=0.5",
        ],
    )
    .spawn()
}

fn running() -> TeamStatus {
    TeamStatus {
        header: Header {
            stamp: Time::from_nanos(20 * TS_NS),
            frame_id: String::new(),
        },
        state: TeamStatus::RUNNING,
        reason: String::new(),
        arm_names: vec!["arm1".into(), "arm2".into()],
        arm_ready: vec![true, true],
        arm_fault: vec![false, false],
    }
}

struct Harness {
    _c: Container,
    left: Publisher<PoseStamped>,
    right: Publisher<PoseStamped>,
    status: Publisher<TeamStatus>,
    cmd: Subscription<TwistStamped>,
    comp: Subscription<TwistStamped>,
}

impl Harness {
    fn new(domain: u16) -> Harness {
        let c = loopback_container(domain);
        let n = c.node("fail_safe_harness").build().unwrap();
        let rel = qos::reliable_state();
        let deep = qos::reliable_state().history(qos::History::KeepLast { depth: 5000 });
        Harness {
            left: n
                .publisher(&coop_graph::topics::ee_pose("arm1"), rel.clone())
                .unwrap(),
            right: n
                .publisher(&coop_graph::topics::ee_pose("arm2"), rel)
                .unwrap(),
            status: n
                .publisher(coop_graph::topics::TEAM_STATUS, qos::latched())
                .unwrap(),
            cmd: n
                .subscription(&coop_graph::topics::cmd_vel("platform1"), deep.clone())
                .unwrap(),
            comp: n
                .subscription(&coop_graph::topics::ee_compensation("platform1"), deep)
                .unwrap(),
            _c: c,
        }
    }

    /// Both poses of step k (the EE centre 0.1 m ahead of d_x: cmd_vel (0.1, 0, 0) with c_x = 0.5),
    /// resent every 200 ms until cmd_vel(k) is in; returns its vx.
    fn step(&self, k: i64, timeout: Duration) -> f64 {
        let (l, r) = (Vector3::new(0.9, 0.25, 0.9), Vector3::new(0.9, -0.25, 0.9));
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            self.left.publish(pose(k, &l)).unwrap();
            self.right.publish(pose(k, &r)).unwrap();
            let t1 = Instant::now();
            while t1.elapsed() < Duration::from_millis(200) {
                if let Some(m) = self.cmd.recv_timeout(Duration::from_millis(5)) {
                    if m.header.stamp.to_nanos() == k * TS_NS {
                        return m.twist.linear.x;
                    }
                }
            }
        }
        panic!("no cmd_vel for step {k} within {timeout:?}");
    }
}

#[test]
fn a_silent_supervisor_ramps_cmd_vel_to_zero_by_step_in_lockstep() {
    let domain = 125;
    let mut node = spawn(domain, "lockstep", 0.3);
    assert!(
        node.wait_for_log("/platform1/base_coordinator up", Duration::from_secs(20)),
        "node did not start: {}",
        node.log()
    );
    let h = Harness::new(domain);
    h.status.publish(running()).unwrap();
    let mut v = vec![h.step(0, Duration::from_secs(30))];
    assert!((v[0] - 0.1).abs() < 1e-12, "cmd_vel {}", v[0]);
    // the poses go on, the heartbeat does not: after 0.3 s (wall) the stop begins, 0.1 m/s at 0.5 m/s^2
    // takes 0.2 s = 200 steps
    let t0 = Instant::now();
    let mut k = 1;
    while t0.elapsed() < Duration::from_secs(60) {
        let x = h.step(k, Duration::from_secs(5));
        v.push(x);
        if x == 0.0 {
            break;
        }
        k += 1;
        if x > 0.1 - 1e-9 {
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    let first_stop = v
        .iter()
        .position(|x| *x < 0.1 - 1e-9)
        .expect("never slowed down");
    let zero = v.iter().position(|x| *x == 0.0).expect("never zero");
    println!(
        "lockstep fail safe: the ramp began at step {first_stop} ({:.3} s wall after the last status), zero at step {zero}",
        t0.elapsed().as_secs_f64()
    );
    assert!(first_stop > 0);
    // the ramp is the controlled stop's: monotone, 200 steps long (+-1 for the first step's phase)
    assert!(v.windows(2).all(|w| w[1] <= w[0]), "{v:?}");
    let len = zero - first_stop;
    assert!((199..=201).contains(&len), "ramp of {len} steps");
    assert!(
        node.log().contains("fail-safe: no team status"),
        "{}",
        node.log()
    );
}

#[test]
fn with_the_hardware_and_the_supervisor_gone_realtime_cmd_vel_reaches_zero_by_wall_time() {
    let domain = 126;
    // a 1 s bound: a loaded machine does not stall the harness's live loop that long
    let mut node = spawn(domain, "realtime", 1.0);
    assert!(
        node.wait_for_log("/platform1/base_coordinator up", Duration::from_secs(20)),
        "node did not start: {}",
        node.log()
    );
    let h = Harness::new(domain);
    h.status.publish(running()).unwrap();
    // 0.5 s of a live loop at about 1 kHz, with the heartbeat
    let mut k = 0;
    let mut last_beat = Instant::now();
    let t_live = Instant::now();
    while t_live.elapsed() < Duration::from_millis(500) {
        let x = h.step(k, Duration::from_secs(30));
        assert!((x - 0.1).abs() < 1e-12, "cmd_vel {x} at step {k}");
        if last_beat.elapsed() >= coop_lockstep::liveness::STATUS_PERIOD {
            h.status.publish(running()).unwrap();
            last_beat = Instant::now();
        }
        k += 1;
    }
    // everything falls silent: the fail safe (1 s) and the wall-clock ramp (0.2 s) bring cmd_vel to 0
    let t_silent = Instant::now();
    let mut after: Vec<(f64, i64, f64)> = vec![];
    while t_silent.elapsed() < Duration::from_secs(10) {
        if let Some(m) = h.cmd.recv_timeout(Duration::from_millis(10)) {
            let s = m.header.stamp.to_nanos() / TS_NS;
            if s >= k {
                after.push((t_silent.elapsed().as_secs_f64(), s, m.twist.linear.x));
                if m.twist.linear.x == 0.0 {
                    break;
                }
            }
        }
    }
    let (t_zero, k_zero, _) = *after
        .last()
        .filter(|a| a.2 == 0.0)
        .unwrap_or_else(|| panic!("cmd_vel never zero: {after:?}\n{}", node.log()));
    println!(
        "realtime fail safe: {} cmd_vel after the silence, zero {:.3} s after it (bound 1 s + ramp 0.1 s), at step {k_zero}",
        after.len(),
        t_zero
    );
    assert!(
        after
            .windows(2)
            .all(|w| w[1].2 <= w[0].2 && w[1].1 > w[0].1),
        "{after:?}"
    );
    assert!(after.len() >= 3, "not a ramp: {after:?}");
    // the wall-clock ramp commands the platform only: no ee_compensation (33) for arms it cannot see (an
    // arm still running holds its reference on a stale compensation, moving with its platform as a
    // silent arm held by its hardware does)
    let mut ramp_comps = vec![];
    while let Some(m) = h.comp.try_recv() {
        let s = m.header.stamp.to_nanos() / TS_NS;
        if s >= k {
            ramp_comps.push(s);
        }
    }
    assert!(
        ramp_comps.is_empty(),
        "ee_compensation of steps {ramp_comps:?} during the wall ramp"
    );
    assert!(
        node.log().contains("fail-safe: no team status"),
        "{}",
        node.log()
    );
}

// The stop's ramp, without a process.

#[test]
fn the_ramp_never_increases_and_ends_at_zero_within_its_duration() {
    let u0 = Vector3::new(0.06, -0.03, 0.05);
    let s = PlatformStop::begin(
        StopCause::StatusSilent(Duration::from_millis(310)),
        10,
        u0,
        (0.2, 0.4),
        Instant::now(),
    );
    let ts = 0.001;
    let mut last = f64::INFINITY;
    for k in 10..(10 + (s.duration / ts) as i64 + 2) {
        let v = s.velocity(k, ts);
        assert!(v.norm() <= last + 1e-15);
        // the direction is kept: the platform stops along its path
        assert!((v.normalize() - u0.normalize()).norm() < 1e-12 || v == Vector3::zeros());
        last = v.norm();
    }
    assert!(s.at_rest(10 + (s.duration / ts).ceil() as i64, ts));
    assert!(!s.at_rest(11, ts));
}

#[test]
fn the_wall_step_counts_steps_from_the_stop() {
    let t0 = Instant::now();
    let s = PlatformStop::begin(
        StopCause::PoseSilent("arm2".into(), Duration::from_millis(300)),
        500,
        Vector3::new(0.05, 0.0, 0.0),
        (0.2, 0.4),
        t0,
    );
    assert_eq!(s.wall_step(t0, 0.001), 500);
    assert_eq!(s.wall_step(t0 + Duration::from_millis(25), 0.001), 525);
    assert_eq!(
        s.cause.to_string(),
        "fail-safe: no ee_pose of arm2 for 0.300 s"
    );
}

//! The lockstep protocol of the bridge, in process: the bridge as one node of a container, a scripted team as
//! another (in-memory delivery; it plays the arms, the coordinator and the supervisor). Checks the resend of
//! an unanswered step, that past and malformed references are refused, that the world waits at step 0 for the
//! supervisor's RUNNING (its stamp is t_s), the end at t_s + duration, the step count and the stamps of every
//! output.

use std::time::{Duration, Instant};

use coop_lockstep::StepClock;
use coop_msgs::geometry_msgs::{TwistStamped, WrenchStamped};
use coop_msgs::msg::TeamStatus;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::qos;
use coop_sim_bridge_node::{declare, SimBridge, DEFAULT_NAME};

/// The sim bridge's steps of 1 ms.
const MS: StepClock = StepClock::from_nanos(1_000_000);

use coop_test_support::workspace_root as root;

fn header(k: u64) -> Header {
    Header {
        stamp: MS.stamp_of(k as i64),
        frame_id: String::new(),
    }
}

fn reference(js: &JointState, k: u64, n: usize) -> JointTrajectory {
    JointTrajectory {
        header: header(k),
        joint_names: js.name.clone(),
        points: vec![JointTrajectoryPoint {
            positions: js.position[..n].to_vec(),
            velocities: vec![0.0; n],
            accelerations: vec![0.0; n],
            ..Default::default()
        }],
    }
}

#[test]
fn lockstep_resends_refuses_bad_inputs_and_stops_at_the_duration() {
    let dir = std::env::temp_dir().join(format!("simbridge_lockstep_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("p.yaml");
    let world = root().join("params/world_2arms.yaml");
    std::fs::write(
        &params,
        format!(
            "/sim_bridge:\n  ros__parameters:\n    world_file: {}\n    team:\n      arms: [arm1, arm2]\n      platforms: [platform1]\n      robots: [robot1]\n    duration: 0.05\n    settle_time: 0.05\n    resend_timeout: 0.05\n    linger: 0.0\n    tf_every: 5\n",
            world.display()
        ),
    )
    .unwrap();
    let c = coop_test_support::runtime::loopback(198)
        .args(&["--ros-args", "--params-file", params.to_str().unwrap()])
        .build();
    let team = c.node("team").build().unwrap();
    let rel = qos::reliable_state();
    let js: Vec<_> = ["arm1", "arm2"]
        .iter()
        .map(|a| {
            team.subscription::<JointState>(&format!("/{a}/joint_states"), rel.clone())
                .unwrap()
        })
        .collect();
    let wr = team
        .subscription::<WrenchStamped>("/arm1/wrench", rel.clone())
        .unwrap();
    let status = team
        .publisher::<TeamStatus>("/team/status", qos::latched())
        .unwrap();
    let refs: Vec<_> = ["arm1", "arm2"]
        .iter()
        .map(|a| {
            team.publisher::<JointTrajectory>(&format!("/{a}/joint_reference"), rel.clone())
                .unwrap()
        })
        .collect();
    let cmd = team
        .publisher::<TwistStamped>("/platform1/cmd_vel", rel.clone())
        .unwrap();

    let node = declare(c.node(DEFAULT_NAME)).build().unwrap();
    let bridge = SimBridge::new(node).unwrap();
    let handle = std::thread::spawn(move || bridge.run());

    let mut seen_step0 = 0;
    let mut running_sent = false;
    let mut k_expected: u64 = 0;
    let t0 = Instant::now();
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "team loop timed out at step {k_expected}"
        );
        if handle.is_finished() {
            break;
        }
        let Some(m1) = js[0].recv_timeout(Duration::from_millis(100)) else {
            continue;
        };
        let m2 = js[1]
            .recv_timeout(Duration::from_secs(5))
            .expect("arm2 joint_states of the same step");
        let k = MS.step_of(m1.header.stamp.sec, m1.header.stamp.nanosec) as u64;
        assert_eq!(
            MS.step_of(m2.header.stamp.sec, m2.header.stamp.nanosec) as u64,
            k
        );
        let w = wr.recv_timeout(Duration::from_secs(5)).expect("wrench");
        assert_eq!(w.header.frame_id, "arm1_ft_sensor");
        assert_eq!(
            MS.step_of(w.header.stamp.sec, w.header.stamp.nanosec) as u64,
            k
        );
        if k == 0 {
            seen_step0 += 1;
            if seen_step0 == 1 {
                continue; // leave step 0 unanswered: the bridge must resend it
            }
            // A malformed reference (wrong length) is refused, not stepped on.
            refs[0].publish(reference(&m1, 0, 3)).unwrap();
        }
        assert_eq!(k, k_expected, "steps come in order, each once answered");
        if k > 2 {
            // A reference of a past step is dropped.
            refs[1].publish(reference(&m2, k - 2, 7)).unwrap();
        }
        refs[0].publish(reference(&m1, k, 7)).unwrap();
        refs[1].publish(reference(&m2, k, 7)).unwrap();
        cmd.publish(TwistStamped {
            header: header(k),
            ..Default::default()
        })
        .unwrap();
        if k == 0 && !running_sent {
            // the supervisor: every arm answered step 0, the trajectory starts 20 steps after step 1
            running_sent = true;
            status
                .publish(TeamStatus {
                    header: header(21),
                    state: TeamStatus::RUNNING,
                    reason: String::new(),
                    arm_names: vec!["arm1".into(), "arm2".into()],
                    arm_ready: vec![true, true],
                    arm_fault: vec![false, false],
                })
                .unwrap();
        }
        k_expected = k + 1;
    }
    let summary = handle.join().unwrap().expect("bridge run");
    assert!(seen_step0 >= 2, "step 0 was not resent");
    assert!(summary.resends >= 1);
    assert_eq!(summary.bad_inputs, 1);
    assert_eq!(summary.stop_reason, "duration reached");
    assert_eq!(summary.start_step, 21, "t_s = the RUNNING stamp");
    assert_eq!(summary.steps, 21 + 50);
    c.close(Duration::from_millis(10));
}

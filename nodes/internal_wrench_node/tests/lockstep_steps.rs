//! Every lockstep step gets exactly one internal wrench, also with an arm's queue running ahead and with
//! resends. The node runs in one container with a scripted sim bridge (in memory; DDS domain 47, loopback,
//! only for the container's participant). Per step `k` the script publishes arm 1's wrench of step `k+1`
//! BEFORE the other arms' wrenches of step `k` (arm 1's queue a step ahead: what made the session-2 node,
//! which kept one latest wrench per arm, drop steps) and waits for `/object/internal_wrench(k)`; every 7th
//! step it then resends every arm's wrench of `k`, as the lockstep sim bridge does when it waits too long,
//! and waits for the republished `k-1` and `k`. Checked: the first publications are steps 0..N in order,
//! each once, with the measured/internal/external values of THAT step's wrenches ((24)-(26) via the
//! crate's analysis) and each arm's grasp point (its `grasp.rho`); each republication is identical to the
//! first one; the summary counts agree.
//! No timing assert: every wait is for a message, with a generous deadline that only turns a hang into a
//! failure.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use coop_internal_wrench_node::analysis::{split, ArmGeometry, ArmWrenches};
use coop_internal_wrench_node::{declare, sensor_in_ee, InternalWrenchNode, DEFAULT_NAME};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Vector3 as MsgVector3, Wrench, WrenchStamped};
use coop_msgs::msg::InternalWrenchArray;
use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, RosArgs};
use coop_test_support::runtime::loopback_container;
use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector6};

const DOMAIN: u16 = 47;
const STEPS: i64 = 300;
const RESEND_EVERY: i64 = 7;
const WAIT: Duration = Duration::from_secs(30);
const ARMS: [&str; 4] = ["arm1", "arm2", "arm3", "arm4"];
const RHO: [f64; 12] = [
    0.39, -0.24, 0.0, 0.39, 0.24, 0.0, -0.39, -0.28, 0.0, -0.39, 0.28, 0.0,
];
const ETA: [f64; 16] = [
    0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
];
const URDFS: [&str; 4] = ["robot1", "robot1", "robot2", "robot2"];
const TIPS: [&str; 4] = [
    "left_iiwa_ee",
    "right_iiwa_ee",
    "right_lwr_ee",
    "left_lwr_ee",
];
const SENSORS: [&str; 4] = [
    "left_iiwa_ft_sensor",
    "right_iiwa_ft_sensor",
    "right_lwr_ft_sensor",
    "left_lwr_ft_sensor",
];

use coop_test_support::workspace_root as root;

fn urdf(i: usize) -> PathBuf {
    root().join(format!("urdf/{}.urdf", URDFS[i]))
}

fn list(v: impl IntoIterator<Item = String>) -> String {
    format!("[{}]", v.into_iter().collect::<Vec<_>>().join(", "))
}

/// The wrist wrench of arm `i` at step `k` (distinct per arm and step, so a mix-up shows).
fn wrench(i: usize, k: i64) -> Vector6<f64> {
    let t = k as f64 * 1e-3;
    let a = i as f64;
    Vector6::new(
        (3.0 * t + a).sin() * 4.0 + a,
        -1.5 + 0.1 * a + t,
        -7.8 - 0.3 * a + (5.0 * t).cos(),
        0.05 * a - 0.2 * t,
        0.1 * (2.0 * t + a).cos(),
        -0.02 * a,
    )
}

fn stamp(k: i64) -> Time {
    let ns = k * 1_000_000;
    Time {
        sec: (ns / 1_000_000_000) as i32,
        nanosec: (ns % 1_000_000_000) as u32,
    }
}

fn msg(i: usize, k: i64) -> WrenchStamped {
    let w = wrench(i, k);
    WrenchStamped {
        header: Header {
            stamp: stamp(k),
            frame_id: SENSORS[i].to_string(),
        },
        wrench: Wrench {
            force: MsgVector3 {
                x: w[0],
                y: w[1],
                z: w[2],
            },
            torque: MsgVector3 {
                x: w[3],
                y: w[4],
                z: w[5],
            },
        },
    }
}

fn six(w: &Wrench) -> Vector6<f64> {
    Vector6::new(
        w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z,
    )
}

fn step_of(m: &InternalWrenchArray) -> i64 {
    (m.header.stamp.sec as i64 * 1_000_000_000 + m.header.stamp.nanosec as i64 + 500_000)
        .div_euclid(1_000_000)
}

#[test]
fn every_lockstep_step_gets_exactly_one_internal_wrench_with_an_arm_ahead_and_resends() {
    let dir = std::env::temp_dir().join(format!("coop_iw_lockstep_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let summary = dir.join("summary.json");
    let yaml = dir.join("params.yaml");
    let f64s = |v: &[f64]| list(v.iter().map(|x| format!("{x:?}")));
    std::fs::write(
        &yaml,
        format!(
            "/internal_wrench:\n  ros__parameters:\n    mode: lockstep\n    arms: {}\n    grasp:\n      rho: {}\n      eta: {}\n    urdfs: {}\n    root_links: {}\n    tip_links: {}\n    sensor_links: {}\n    summary_file: {}\n",
            list(ARMS.iter().map(|s| s.to_string())),
            f64s(&RHO),
            f64s(&ETA),
            list((0..4).map(|i| urdf(i).display().to_string())),
            list((0..4).map(|_| "base_link".to_string())),
            list(TIPS.iter().map(|s| s.to_string())),
            list(SENSORS.iter().map(|s| s.to_string())),
            summary.display()
        ),
    )
    .unwrap();

    // the node's geometry, for the expected values
    let geo: Vec<ArmGeometry> = (0..4)
        .map(|i| {
            let q = &ETA[4 * i..4 * i + 4];
            ArmGeometry {
                rho: Vector3::new(RHO[3 * i], RHO[3 * i + 1], RHO[3 * i + 2]),
                eta: UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
                sensor_in_ee: sensor_in_ee(&urdf(i), "base_link", TIPS[i], SENSORS[i], ARMS[i])
                    .unwrap(),
            }
        })
        .collect();
    let rho: Vec<Vector3<f64>> = geo.iter().map(|g| g.rho).collect();
    let expected = |k: i64| -> Vec<ArmWrenches> {
        let f: Vec<Vector6<f64>> = (0..4).map(|i| geo[i].to_object(&wrench(i, k))).collect();
        let mut out = vec![ArmWrenches::default(); 4];
        split(&rho, &f, &mut out).unwrap();
        out
    };

    let c = loopback_container(DOMAIN);
    let args = RosArgs::parse(&["--ros-args", "--params-file", yaml.to_str().unwrap()]).unwrap();
    let handle = declare(c.node(DEFAULT_NAME))
        .with_args(args)
        .build()
        .expect("internal_wrench node");
    let node = InternalWrenchNode::new(handle).expect("node");
    let sim = c.node("scripted_sim").build().unwrap();
    let pubs: Vec<_> = ARMS
        .iter()
        .map(|a| {
            sim.publisher::<WrenchStamped>(&format!("/{a}/wrench"), qos::reliable_state())
                .unwrap()
        })
        .collect();
    let sub = sim
        .subscription::<InternalWrenchArray>("/object/internal_wrench", qos::reliable_state())
        .unwrap();
    let runner = std::thread::spawn(move || node.run());

    let recv = |what: &str| -> InternalWrenchArray {
        let t0 = Instant::now();
        match sub.receiver().recv_timeout(WAIT) {
            Ok(m) => m,
            Err(_) => panic!(
                "no /object/internal_wrench ({what}) within {:?}",
                t0.elapsed()
            ),
        }
    };
    let check = |m: &InternalWrenchArray, k: i64| {
        assert_eq!(m.arms.len(), 4);
        let want = expected(k);
        for (j, (e, w)) in m.arms.iter().zip(&want).enumerate() {
            assert_eq!(e.arm_id as usize, j + 1);
            assert_eq!(e.arm_name, ARMS[j]);
            assert_eq!(
                [e.grasp_point.x, e.grasp_point.y, e.grasp_point.z],
                RHO[3 * j..3 * j + 3],
                "arm {}: grasp_point is its grasp.rho",
                j + 1
            );
            assert_eq!(step_of(m), k);
            for (got, want, what) in [
                (six(&e.measured), w.measured, "measured"),
                (six(&e.internal), w.internal, "internal"),
                (six(&e.external), w.external, "external"),
            ] {
                assert!(
                    (got - want).norm() < 1e-12,
                    "step {k}, arm {}: {what} {got} != {want}",
                    j + 1
                );
            }
        }
    };

    let mut firsts: Vec<InternalWrenchArray> = vec![];
    let mut resends = 0u64;
    let mut republished = 0u64;
    pubs[0].publish(msg(0, 0)).unwrap();
    for k in 0..STEPS {
        // arm 1's next step is queued before the other arms' current one
        pubs[0].publish(msg(0, k + 1)).unwrap();
        for (i, p) in pubs.iter().enumerate().skip(1) {
            p.publish(msg(i, k)).unwrap();
        }
        let m = recv(&format!("first publication of step {k}"));
        assert_eq!(step_of(&m), k, "step {k} expected, got {}", step_of(&m));
        check(&m, k);
        firsts.push(m);
        if k % RESEND_EVERY == 3 {
            // a full resend of step k (the lockstep sim bridge's, every output of the step again)
            for (i, p) in pubs.iter().enumerate() {
                p.publish(msg(i, k)).unwrap();
            }
            resends += 1;
            for s in [k - 1, k] {
                let r = recv(&format!(
                    "republication of step {s} after the resend of {k}"
                ));
                assert_eq!(step_of(&r), s, "republication order");
                assert_eq!(r, firsts[s as usize], "republished step {s} differs");
                republished += 1;
            }
        }
    }
    assert!(
        sub.try_recv().is_none(),
        "a step was published more than once"
    );
    assert_eq!(firsts.len() as i64, STEPS);
    c.shutdown().trigger();
    runner.join().unwrap().expect("node run");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    // arm 1's step STEPS is in (it is a step ahead), the others' not: STEPS steps computed
    assert_eq!(s["published"], STEPS, "{s:#}");
    assert_eq!(s["republished"], republished, "{s:#}");
    assert_eq!(s["superseded"], 0, "{s:#}");
    assert_eq!(s["late"], 0, "{s:#}");
    assert_eq!(s["arms"][0]["samples"], STEPS, "{s:#}");
    assert!(resends >= 40, "{resends} resends");
    let _ = std::fs::remove_dir_all(&dir);
}

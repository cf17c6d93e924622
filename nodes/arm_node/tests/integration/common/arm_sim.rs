//! A test process playing the sim bridge for one arm over DDS: per step it publishes joint_states(k)
//! (perfect tracking: q(k) = the last joint reference), wrench(k), desired twist(k) and
//! ee_compensation(k-1), then waits (bounded, with resends) for joint_reference(k).
#![allow(dead_code)]

use std::time::{Duration, Instant};

use coop_model::{forward_kinematics, frame_placement, Data, Model};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{
    PoseStamped, Twist, TwistStamped, Vector3 as V3, Wrench, WrenchStamped,
};
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_msgs::trajectory_msgs::JointTrajectory;
use coop_runtime::{qos, Container, NodeHandle, Publisher, Subscription};
use nalgebra::{Isometry3, Vector3, Vector6};

pub const URDF: &str = "urdf/robot2.urdf";
pub const TIP: &str = "left_lwr_ee";
pub const SENSOR: &str = "left_lwr_ft_sensor";
pub const Q0: [f64; 7] = [0.2, 0.7, -0.1, -1.3, 0.2, 0.9, 0.1];

pub struct ArmSim {
    pub c: Container,
    pub node: NodeHandle,
    js: Publisher<JointState>,
    wr: Publisher<WrenchStamped>,
    tw: Publisher<TwistStamped>,
    comp: Publisher<TwistStamped>,
    refs: Subscription<JointTrajectory>,
    pub poses: Subscription<PoseStamped>,
    pub model: Model,
    data: Data,
    pub names: Vec<String>,
    pub q: [f64; 7],
    pub k: i64,
    pub ts_ns: i64,
}

pub struct StepInputs {
    /// Force (base axes) applied at the end-effector origin, as the object would push.
    pub force_base: Vector3<f64>,
    pub twist: Vector6<f64>,
    pub compensation: Vector6<f64>,
}

impl Default for StepInputs {
    fn default() -> Self {
        StepInputs {
            force_base: Vector3::zeros(),
            twist: Vector6::zeros(),
            compensation: Vector6::zeros(),
        }
    }
}

fn stamp(k: i64, ts_ns: i64) -> Time {
    Time::from_nanos(k * ts_ns)
}

fn twist_msg(k: i64, ts_ns: i64, frame: &str, v: &Vector6<f64>) -> TwistStamped {
    TwistStamped {
        header: Header {
            stamp: stamp(k, ts_ns),
            frame_id: frame.into(),
        },
        twist: Twist {
            linear: V3 {
                x: v[0],
                y: v[1],
                z: v[2],
            },
            angular: V3 {
                x: v[3],
                y: v[4],
                z: v[5],
            },
        },
    }
}

impl ArmSim {
    pub fn new(c: Container) -> ArmSim {
        let node = c.node("sim_harness").build().unwrap();
        let rel = qos::reliable_state();
        let root = coop_test_support::workspace_root();
        let model = Model::from_urdf_chain(root.join(URDF), "base_link", TIP).unwrap();
        let data = Data::new(&model);
        ArmSim {
            js: node
                .publisher(&coop_graph::topics::joint_states("arm1"), rel.clone())
                .unwrap(),
            wr: node
                .publisher(&coop_graph::topics::wrench("arm1"), rel.clone())
                .unwrap(),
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
                .subscription(
                    &coop_graph::topics::joint_reference("arm1"),
                    qos::reliable_state().history(qos::History::KeepLast { depth: 100 }),
                )
                .unwrap(),
            poses: node
                .subscription(
                    &coop_graph::topics::ee_pose("arm1"),
                    qos::reliable_state().history(qos::History::KeepLast { depth: 100 }),
                )
                .unwrap(),
            names: model.joint_names().to_vec(),
            model,
            data,
            q: Q0,
            k: 0,
            ts_ns: 1_000_000,
            c,
            node,
        }
    }

    /// (tip pose, sensor pose) in the base frame at `q`.
    pub fn fk(&mut self, q: &[f64; 7]) -> (Isometry3<f64>, Isometry3<f64>) {
        forward_kinematics(&self.model, &mut self.data, q);
        let t = frame_placement(&self.model, &self.data, self.model.frame_id(TIP).unwrap());
        let s = frame_placement(
            &self.model,
            &self.data,
            self.model.frame_id(SENSOR).unwrap(),
        );
        (t, s)
    }

    /// The sensor reading (on the EE by the object, sensor frame at its origin) for a pure force at the EE origin.
    pub fn sensor_wrench(&mut self, force_base: &Vector3<f64>) -> Vector6<f64> {
        let q = self.q;
        let (t, s) = self.fk(&q);
        let r_sb = s.rotation.inverse();
        let f = r_sb * force_base;
        let tau_b = (t.translation.vector - s.translation.vector).cross(force_base);
        let tau = r_sb * tau_b;
        Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    }

    pub fn joint_state(&self, k: i64, q: &[f64]) -> JointState {
        JointState {
            header: Header {
                stamp: stamp(k, self.ts_ns),
                frame_id: String::new(),
            },
            name: self.names.clone(),
            position: q.to_vec(),
            velocity: vec![0.0; q.len()],
            effort: vec![],
        }
    }

    pub fn wrench_msg(&self, k: i64, w: &Vector6<f64>) -> WrenchStamped {
        WrenchStamped {
            header: Header {
                stamp: stamp(k, self.ts_ns),
                frame_id: "arm1_ft_sensor".into(),
            },
            wrench: Wrench {
                force: V3 {
                    x: w[0],
                    y: w[1],
                    z: w[2],
                },
                torque: V3 {
                    x: w[3],
                    y: w[4],
                    z: w[5],
                },
            },
        }
    }

    pub fn publish_js(&self, m: JointState) {
        self.js.publish(m).unwrap();
    }
    pub fn publish_wrench(&self, m: WrenchStamped) {
        self.wr.publish(m).unwrap();
    }

    /// Publishes the inputs of step `self.k` (valid ones).
    pub fn publish_step(&mut self, inp: &StepInputs) {
        let k = self.k;
        let w = self.sensor_wrench(&inp.force_base);
        let q = self.q;
        self.js.publish(self.joint_state(k, &q)).unwrap();
        self.wr.publish(self.wrench_msg(k, &w)).unwrap();
        self.tw
            .publish(twist_msg(k, self.ts_ns, "object", &inp.twist))
            .unwrap();
        if k > 0 {
            self.comp
                .publish(twist_msg(k - 1, self.ts_ns, "platform1", &inp.compensation))
                .unwrap();
        }
    }

    /// Waits for joint_reference(k) (other stamps are collected and ignored).
    pub fn wait_reference(&mut self, k: i64, timeout: Duration) -> Option<JointTrajectory> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Some(m) = self.refs.recv_timeout(Duration::from_millis(10)) {
                let s = m.header.stamp.to_nanos() / self.ts_ns;
                if s == k {
                    return Some(m);
                }
            }
        }
        None
    }

    /// Every reference that arrives within `d` (checks nothing arrives, e.g. for a dropped input).
    pub fn drain_references(&mut self, d: Duration) -> Vec<JointTrajectory> {
        let t0 = Instant::now();
        let mut v = vec![];
        while t0.elapsed() < d {
            if let Some(m) = self.refs.recv_timeout(Duration::from_millis(10)) {
                v.push(m);
            }
        }
        v
    }

    /// One lockstep step: publish, wait for the reference (resending every 200 ms up to `timeout`),
    /// then track it perfectly (q(k+1) = q_r). Panics if it never arrives.
    pub fn step(&mut self, inp: &StepInputs, timeout: Duration) -> JointTrajectory {
        let t0 = Instant::now();
        loop {
            self.publish_step(inp);
            if let Some(r) = self.wait_reference(self.k, Duration::from_millis(200)) {
                let p = &r.points[0];
                assert_eq!(r.joint_names, self.names, "joint names of the reference");
                assert_eq!(p.positions.len(), 7);
                assert!(
                    p.positions
                        .iter()
                        .chain(&p.velocities)
                        .chain(&p.accelerations)
                        .all(|x| x.is_finite()),
                    "non-finite reference at step {}: {:?}",
                    self.k,
                    p
                );
                self.q.copy_from_slice(&p.positions);
                self.k += 1;
                return r;
            }
            assert!(
                t0.elapsed() < timeout,
                "no joint_reference({}) within {timeout:?}",
                self.k
            );
        }
    }

    /// Position of the end effector at the current (= last reference) q, base frame.
    pub fn ee_position(&mut self) -> Vector3<f64> {
        let q = self.q;
        self.fk(&q).0.translation.vector
    }
}

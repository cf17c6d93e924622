//! The scripted team of the tests: publishers of every input of the markers node, the inputs of one
//! step, and a reader of /team/markers, on one container's node.

use coop_markers_node::{declare, MarkersNode, DEFAULT_NAME};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Point, PoseStamped, Vector3};
use coop_msgs::msg::{InternalWrench, InternalWrenchArray, TeamStatus};
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::visualization_msgs::MarkerArray;
use coop_runtime::{qos, Container, Publisher, RosArgs, Subscription};

/// The paper's estimated grasp points rho_i (rho3 with its sign corrected), object frame.
pub const RHO: [[f64; 3]; 4] = [
    [0.39, -0.24, 0.0],
    [0.39, 0.24, 0.0],
    [-0.39, -0.28, 0.0],
    [-0.39, 0.28, 0.0],
];

/// Arm i's internal force at step k: 0 N, 20 N (half of 40), 50 N (above 40), one that changes.
pub fn force(i: usize, k: i64) -> [f64; 3] {
    match i {
        0 => [0.0, 0.0, 0.0],
        1 => [20.0, 0.0, 0.0],
        2 => [0.0, 30.0, 40.0],
        _ => [0.0, -0.01 * k as f64, 0.0],
    }
}

/// The desired object position at step k: 2 mm per step along x (a path point every third step with
/// the default 5 mm spacing); the actual one 1 cm beside it.
pub fn desired_x(k: i64) -> f64 {
    0.002 * k as f64
}

pub fn stamp(k: i64) -> Time {
    Time::from_nanos(k * 1_000_000)
}

/// Publishers of the markers node's inputs and a reader of its output.
pub struct Team {
    pub clock: Publisher<Clock>,
    pub wrench: Publisher<InternalWrenchArray>,
    pub desired: Publisher<PoseStamped>,
    pub pose: Publisher<PoseStamped>,
    pub status: Publisher<TeamStatus>,
    pub markers: Subscription<MarkerArray>,
}

impl Team {
    pub fn new(c: &Container) -> Team {
        let n = c.node("scripted_team").build().unwrap();
        let state = qos::reliable_state();
        Team {
            clock: n.publisher("/clock", qos::clock()).unwrap(),
            wrench: n
                .publisher("/object/internal_wrench", state.clone())
                .unwrap(),
            desired: n.publisher("/object/desired_pose", state.clone()).unwrap(),
            pose: n.publisher("/object/pose", state.clone()).unwrap(),
            status: n.publisher("/team/status", qos::latched()).unwrap(),
            markers: n.subscription("/team/markers", state).unwrap(),
        }
    }

    /// The internal wrench array of step k (`force`, at `RHO`).
    pub fn wrench_of(k: i64) -> InternalWrenchArray {
        let mut m = InternalWrenchArray::default();
        m.header.stamp = stamp(k);
        m.header.frame_id = "object".into();
        for (i, r) in RHO.iter().enumerate() {
            let f = force(i, k);
            let mut e = InternalWrench {
                arm_id: i as u32 + 1,
                arm_name: format!("arm{}", i + 1),
                grasp_point: Point {
                    x: r[0],
                    y: r[1],
                    z: r[2],
                },
                ..Default::default()
            };
            e.header = m.header.clone();
            e.internal.force = Vector3::new(f[0], f[1], f[2]);
            m.arms.push(e);
        }
        m
    }

    pub fn pose_of(k: i64, y: f64) -> PoseStamped {
        let mut p = PoseStamped::default();
        p.header.stamp = stamp(k);
        p.header.frame_id = "world".into();
        p.pose.position = Point {
            x: desired_x(k),
            y,
            z: 1.0,
        };
        p
    }

    pub fn status_of(state: u8, reason: &str) -> TeamStatus {
        TeamStatus {
            state,
            reason: reason.into(),
            ..Default::default()
        }
    }

    /// The inputs of step k (poses and internal wrench), then /clock(k).
    pub fn step(&self, k: i64) {
        self.wrench.publish(Team::wrench_of(k)).unwrap();
        self.desired.publish(Team::pose_of(k, 0.0)).unwrap();
        self.pose.publish(Team::pose_of(k, 0.01)).unwrap();
        self.clock.publish(Clock { clock: stamp(k) }).unwrap();
    }
}

/// The markers node in `c` with the ROS arguments `args` (after `--ros-args`).
pub fn markers_node(c: &Container, args: &[&str]) -> MarkersNode {
    let mut all = vec!["--ros-args"];
    all.extend_from_slice(args);
    let handle = declare(c.node(DEFAULT_NAME))
        .with_args(RosArgs::parse(&all).unwrap())
        .build()
        .expect("markers node");
    MarkersNode::new(handle).expect("node")
}

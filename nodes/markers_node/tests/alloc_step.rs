//! No allocation in a warm markers node's work: per step the scene takes an internal wrench array of four
//! arms, the desired and the actual pose and the status heartbeat, and every 50th step it writes the
//! whole MarkerArray into the kept message and copies that into a second one (`clone_from`, what
//! `Publisher::publish_from` does into a loaned message); 1000 steps after a warm-up that fills both
//! paths to `path.max_points` (from then on the oldest point is dropped for each new one), counted by a
//! counting global allocator. Not covered (the runtime's, measured by its own tests): the subscriptions'
//! and the publisher's queues.

use coop_markers_node::markers::Style;
use coop_markers_node::scene::{Path, Scene};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Point, PoseStamped};
use coop_msgs::msg::{InternalWrench, InternalWrenchArray, TeamStatus};
use coop_msgs::visualization_msgs::MarkerArray;

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

struct Inputs {
    wrench: InternalWrenchArray,
    desired: PoseStamped,
    actual: PoseStamped,
    running: TeamStatus,
    stopped: TeamStatus,
}

impl Inputs {
    fn new() -> Inputs {
        let mut desired = PoseStamped::default();
        desired.header.frame_id = "world".into();
        Inputs {
            wrench: InternalWrenchArray {
                arms: (0..4)
                    .map(|i| InternalWrench {
                        arm_id: i + 1,
                        arm_name: format!("arm{}", i + 1),
                        grasp_point: Point {
                            x: if i < 2 { 0.39 } else { -0.39 },
                            y: if i % 2 == 0 { -0.24 } else { 0.24 },
                            z: 0.0,
                        },
                        ..Default::default()
                    })
                    .collect(),
                ..Default::default()
            },
            actual: desired.clone(),
            desired,
            running: TeamStatus {
                state: TeamStatus::RUNNING,
                ..Default::default()
            },
            stopped: TeamStatus {
                state: TeamStatus::STOPPED,
                reason: "internal force 41.0 N at arm4".into(),
                ..Default::default()
            },
        }
    }

    /// Step k's values, set in place.
    fn set(&mut self, k: i64) {
        let t = k as f64 * 1e-3;
        for (i, e) in self.wrench.arms.iter_mut().enumerate() {
            e.internal.force.x = 10.0 * (t + i as f64).sin();
            e.internal.force.y = 50.0 * (3.0 * t).cos();
        }
        // 6 mm a step: a new path point every step
        self.desired.pose.position.x = 0.006 * k as f64;
        self.actual.pose.position.x = 0.006 * k as f64;
        self.actual.pose.position.y = 0.01;
    }
}

#[test]
fn a_thousand_warm_steps_with_twenty_publications_allocate_nothing() {
    let max_points = 200;
    let mut scene = Scene::new(Style::default(), 0.005, max_points);
    let mut inputs = Inputs::new();
    let mut msg = MarkerArray::default();
    let mut loaned = MarkerArray::default();
    let mut fills = 0;
    let mut step = |k: i64,
                    scene: &mut Scene,
                    inputs: &mut Inputs,
                    msg: &mut MarkerArray,
                    loaned: &mut MarkerArray| {
        inputs.set(k);
        scene.on_internal_wrench(&inputs.wrench);
        scene.on_pose(Path::Desired, &inputs.desired);
        scene.on_pose(Path::Actual, &inputs.actual);
        // the heartbeat, and a stop and a resume now and then (a longer and a shorter text)
        let status = if (k / 100) % 2 == 1 {
            &inputs.stopped
        } else {
            &inputs.running
        };
        scene.on_status(status);
        if k % 50 == 0 {
            scene.fill(&Time::from_nanos(k * 1_000_000), msg);
            loaned.clone_from(msg);
            fills += 1;
        }
    };
    for k in 0..500 {
        step(k, &mut scene, &mut inputs, &mut msg, &mut loaned);
    }
    let (n, ()) = allocations(|| {
        for k in 500..1500 {
            step(k, &mut scene, &mut inputs, &mut msg, &mut loaned);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 warm steps");
    assert_eq!(fills, 30);
    // what was built: outline, 4 arrows, 2 full paths, the status
    assert_eq!(loaned, msg);
    assert_eq!(msg.markers.len(), 8);
    assert_eq!(msg.markers[5].points.len(), max_points);
    assert_eq!(msg.markers[5].points[max_points - 1].x, 0.006 * 1450.0);
    assert_eq!(msg.markers[7].text, "RUNNING", "step 1450: running again");
    assert_eq!(scene.counts().bad_wrenches + scene.counts().bad_poses, 0);
}

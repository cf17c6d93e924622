//! No allocation on the object trajectory node's per-step computation: `Schedule::desired` (start/hold
//! logic and the figure eight's pose and twist) for 1000 steps after a warm-up, counted by a counting global
//! allocator. The second test counts WHOLE turns of `ObjectTrajectoryNode` in a container (in-memory
//! delivery): a scripted sim bridge publishes /clock(k) in a loaned message, the node's turn (the tick
//! recycled, the desired pose and twist of steps k and k+1 filled in loaned messages), the outputs taken
//! and recycled. The node has no diagnostics: no turn is excused.

use coop_control::trajectory::FigureEight;
use coop_object_trajectory_node::Schedule;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_schedule_steps_allocate_nothing() {
    let start = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.9), UnitQuaternion::identity());
    let traj = FigureEight::new(start, 0.5, 20.0, 1.0).unwrap();
    let mut s = Schedule::new(Box::new(traj), 1_000_000, (0.2, 0.4));
    s.start_ns = Some(50_000_000);
    let mut acc = 0.0;
    for k in 0..100 {
        acc += s.desired(k).twist.norm();
    }
    let (n, moved) = allocations(|| {
        let mut moved = 0.0;
        for k in 2000..3000 {
            let d = s.desired(k);
            moved += d.twist.norm() + d.pose.translation.vector.x.abs();
        }
        moved
    });
    assert_eq!(n, 0, "{n} allocations in 1000 trajectory steps");
    assert!(
        moved > 0.0 && acc.is_finite(),
        "the figure eight moved the object"
    );
}

#[test]
fn a_thousand_whole_trajectory_turns_allocate_nothing() {
    use coop_msgs::geometry_msgs::{PoseStamped, TwistStamped};
    use coop_msgs::rosgraph_msgs::Clock;
    use coop_object_trajectory_node::{declare, ObjectTrajectoryNode, DEFAULT_NAME};
    use coop_runtime::executor::{Spin, Turn};
    use coop_runtime::{qos, Subscription};
    use std::time::Instant;

    // params/object_trajectory.yaml for this node only (its '/**' section would reach the peers too)
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let yaml = std::fs::read_to_string(format!("{root}/params/object_trajectory.yaml"))
        .unwrap()
        .replace("/**:", "/object_trajectory:");
    let dir = std::env::temp_dir().join(format!("traj_alloc_turn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("traj.yaml");
    std::fs::write(&params, yaml).unwrap();
    let argv = ["--ros-args", "--params-file", params.to_str().unwrap()];
    // Fixed ROS domain 27 (one container, in-memory delivery; no peers expected).
    let c = coop_test_support::runtime::loopback(27).args(&argv).build();
    let peers = c.node("peers").build().unwrap();
    let clock: coop_runtime::Publisher<Clock> = peers
        .publisher(coop_graph::topics::CLOCK, qos::clock())
        .unwrap();
    let rel = qos::reliable_state();
    let poses: Subscription<PoseStamped> = peers
        .subscription(coop_graph::topics::OBJECT_DESIRED_POSE, rel.clone())
        .unwrap();
    let twists: Subscription<TwistStamped> = peers
        .subscription(coop_graph::topics::OBJECT_DESIRED_TWIST, rel)
        .unwrap();
    let mut node =
        ObjectTrajectoryNode::new(declare(c.node(DEFAULT_NAME)).build().unwrap()).unwrap();
    let (mut n_pose, mut n_twist, mut last_ns) = (0u64, 0u64, -1i64);
    let mut step = |node: &mut ObjectTrajectoryNode, k: i64| {
        let mut m = clock.loan();
        m.clock = coop_msgs::builtin_interfaces::Time::from_nanos(k * 1_000_000);
        clock.publish(m).unwrap();
        let turn = node.spin_once(Instant::now()).unwrap();
        while let Some(m) = poses.try_recv() {
            n_pose += 1;
            last_ns = m.header.stamp.to_nanos();
            poses.recycle(m);
        }
        while let Some(m) = twists.try_recv() {
            n_twist += 1;
            twists.recycle(m);
        }
        (turn, last_ns)
    };
    for k in 0..200 {
        assert_eq!(step(&mut node, k).0, Turn::Busy);
    }
    let (mut total, mut allocating) = (0, vec![]);
    for k in 200..1200 {
        let (n, (turn, ns)) = allocations(|| step(&mut node, k));
        assert_eq!(turn, Turn::Busy);
        assert_eq!(ns, (k + 1) * 1_000_000, "clock(k) publishes step k+1");
        total += n;
        if n > 0 {
            allocating.push((k, n));
        }
    }
    println!(
        "object trajectory: {total} allocations in 1000 whole turns; allocating turns: {}",
        allocating.len()
    );
    assert!(
        allocating.is_empty(),
        "turns that allocated (step, allocations): {:?}",
        &allocating[..allocating.len().min(20)]
    );
    // steps 0 and 1 on the first tick, then one new step per tick
    assert_eq!(n_pose, 1201);
    assert_eq!(n_twist, 1201);
    c.close(std::time::Duration::from_millis(10));
}

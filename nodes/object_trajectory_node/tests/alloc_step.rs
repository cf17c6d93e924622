//! No allocation on the object trajectory node's per-step computation: `Schedule::desired` (start/hold
//! logic and the figure eight's pose and twist) for 1000 steps after a warm-up, counted by a counting global
//! allocator. Not covered (private to the node's loop, reported instead): `publish_step` builds each
//! PoseStamped/TwistStamped with `frame_id: frames::WORLD.to_string()` (one String allocation per message,
//! two per step) and the runtime's publish path.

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
    let mut s = Schedule::new(Box::new(traj), 1_000_000);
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

//! No allocation on the base coordinator's per-step computation: the platform velocity (31)-(32) from the
//! two end-effector positions and the end-effector compensation (33) (coop_control::base, exactly what
//! `BaseCoordinatorNode::try_compute` calls), 1000 steps after a warm-up, counted by a counting global
//! allocator. Not covered (private to the node, reported instead): `try_compute` builds both TwistStamped
//! messages with `twist_msg(.., &self.platform, ..)` (a frame_id String each) and clones both for its
//! resend cache (two more Strings): four allocations per step in the node, plus the runtime's publish.

use coop_base_coordinator_node::step_of;
use coop_control::base::{ee_compensation, platform_velocity, BasePotential};
use coop_msgs::builtin_interfaces::Time;
use nalgebra::{Vector3, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_coordinator_steps_allocate_nothing() {
    let v = BasePotential::paper();
    let step = |k: i64| -> (i64, Vector3<f64>, Vector6<f64>) {
        let t = k as f64 * 1e-3;
        let pl = Vector3::new(0.85 + 0.05 * t.sin(), 0.28, 0.2);
        let pr = Vector3::new(0.80, -0.28 + 0.01 * t.cos(), 0.2);
        let u = platform_velocity(&v, &pl, &pr);
        let stamp = Time::from_nanos(k * 1_000_000);
        (step_of(&stamp, 1_000_000), u, ee_compensation(&u))
    };
    for k in 0..100 {
        step(k);
    }
    let (n, last) = allocations(|| {
        let mut last = (0, Vector3::zeros(), Vector6::zeros());
        for k in 100..1100 {
            last = step(k);
            assert_eq!(last.0, k);
        }
        last
    });
    assert_eq!(n, 0, "{n} allocations in 1000 coordinator steps");
    // (33) is the negated platform velocity, and the grasps ahead of d_x drive the platform forward
    assert_eq!(last.2[0], -last.1.x);
    assert!(last.1.x > 0.0);
}

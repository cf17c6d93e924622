//! No allocation on the internal wrench node's per-step computation: the per-step bookkeeping
//! (`collect::Collector`: offer per arm, with arm 1 a step ahead and a full resend every 10th step), every
//! arm's sensor wrench to the object frame (`ArmGeometry::to_object`) and the internal/external split
//! (24)-(26) (`analysis::split`) for the paper's four arms, 1000 steps after a warm-up, counted by a
//! counting global allocator. Not covered
//! (private to the node's loop, reported instead): building the InternalWrenchArray message per step
//! (a Vec of per-arm entries with their String names) and the runtime's publish path.

use coop_internal_wrench_node::analysis::{split, ArmGeometry, ArmWrenches};
use coop_internal_wrench_node::collect::{Collector, Offer};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn a_thousand_internal_wrench_steps_allocate_nothing() {
    let rho = [
        Vector3::new(0.39, -0.24, 0.0),
        Vector3::new(0.39, 0.24, 0.0),
        Vector3::new(-0.39, -0.28, 0.0),
        Vector3::new(-0.39, 0.28, 0.0),
    ];
    let geo: Vec<ArmGeometry> = rho
        .iter()
        .enumerate()
        .map(|(i, r)| ArmGeometry {
            rho: *r,
            eta: UnitQuaternion::from_euler_angles(
                0.0,
                0.0,
                if i < 2 { std::f64::consts::PI } else { 0.0 },
            ),
            sensor_in_ee: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, -0.05),
                UnitQuaternion::identity(),
            ),
        })
        .collect();
    let mut f = [Vector6::zeros(); 4];
    let mut out = [ArmWrenches::default(); 4];
    let mut c = Collector::new(4);
    c.offer(0, 0, (0, 0), Vector6::new(0.0, -0.2, -7.8, 0.01, 0.0, 0.0));
    let (mut computed, mut resent) = (0u64, 0u64);
    let h = |i: usize, k: i64| {
        let s = (k as f64 * 1e-3 + i as f64).sin();
        Vector6::new(0.5 * s, -0.2, -7.8 + s, 0.01, 0.02 * s, 0.0)
    };
    let mut step = |k: i64, f: &mut [Vector6<f64>; 4], out: &mut [ArmWrenches; 4]| {
        let mut offers = [Offer::Pending; 5];
        offers[0] = c.offer(0, k + 1, (0, 0), h(0, k + 1)); // arm 1 a step ahead
        for (i, o) in offers.iter_mut().enumerate().take(4).skip(1) {
            *o = c.offer(i, k, (0, 0), h(i, k));
        }
        if k % 10 == 5 {
            for i in 0..4 {
                offers[4] = c.offer(i, k, (0, 0), h(i, k));
            }
        }
        for o in offers {
            match o {
                Offer::Complete(s) => {
                    let raw = c.wrenches(s).expect("complete step");
                    for (i, g) in geo.iter().enumerate() {
                        f[i] = g.to_object(&raw[i]);
                    }
                    split(&rho, f, out).unwrap();
                    c.set_result(s, out);
                    computed += 1;
                }
                Offer::Resent(s) => {
                    assert!(c.result(s).is_some());
                    resent += 1;
                }
                _ => {}
            }
        }
    };
    for k in 0..100 {
        step(k, &mut f, &mut out);
    }
    let (n, ()) = allocations(|| {
        for k in 100..1100 {
            step(k, &mut f, &mut out);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1000 internal wrench steps");
    assert_eq!((computed, resent), (1100, 110), "every step computed once");
    // the split is a decomposition: internal + external = measured, for every arm
    for o in &out {
        assert!((o.internal + o.external - o.measured).norm() < 1e-9);
        assert!(o.measured.norm() > 1.0);
    }
}

//! No allocation on the internal wrench node's per-step computation: every arm's sensor wrench to the
//! object frame (`ArmGeometry::to_object`) and the internal/external split (24)-(26) (`analysis::split`) for
//! the paper's four arms, 1000 steps after a warm-up, counted by a counting global allocator. Not covered
//! (private to the node's loop, reported instead): building the InternalWrenchArray message per step
//! (a Vec of per-arm entries with their String names) and the runtime's publish path.

use coop_internal_wrench_node::analysis::{split, ArmGeometry, ArmWrenches};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

// Counting global allocator: counts, per thread, the allocations (alloc, alloc_zeroed, realloc) made while
// that thread has counting switched on, so the test harness's other threads do not disturb the count.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCS.with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    COUNTING.with(|c| c.set(true));
    let before = ALLOCS.with(|a| a.get());
    let r = f();
    let n = ALLOCS.with(|a| a.get()) - before;
    COUNTING.with(|c| c.set(false));
    (n, r)
}

#[test]
fn the_counting_allocator_counts() {
    let (n, v) = allocations(|| std::hint::black_box(vec![1u8; 100]));
    assert!(n >= 1, "a Vec allocation was not counted");
    drop(v);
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
    let step = |k: usize, f: &mut [Vector6<f64>; 4], out: &mut [ArmWrenches; 4]| {
        for (i, g) in geo.iter().enumerate() {
            let s = (k as f64 * 1e-3 + i as f64).sin();
            let h = Vector6::new(0.5 * s, -0.2, -7.8 + s, 0.01, 0.02 * s, 0.0);
            f[i] = g.to_object(&h);
        }
        assert!(split(&rho, f, out));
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
    // the split is a decomposition: internal + external = measured, for every arm
    for o in &out {
        assert!((o.internal + o.external - o.measured).norm() < 1e-9);
        assert!(o.measured.norm() > 1.0);
    }
}

//! No allocation on the object trajectory node's per-step computation: `Schedule::desired` (start/hold
//! logic and the figure eight's pose and twist) for 1000 steps after a warm-up, counted by a counting global
//! allocator. Not covered (private to the node's loop, reported instead): `publish_step` builds each
//! PoseStamped/TwistStamped with `frame_id: frames::WORLD.to_string()` (one String allocation per message,
//! two per step) and the runtime's publish path.

use coop_control::trajectory::FigureEight;
use coop_object_trajectory_node::Schedule;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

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

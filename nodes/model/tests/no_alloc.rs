//! The algorithms allocate nothing after `Data::new`: a counting global allocator (counting only on the
//! test's own thread) sees zero allocations across many calls.

use coop_model::{
    aba, crba, forward_kinematics, frame_jacobian, frame_placement, gravity_torque,
    nonlinear_effects, rnea, Data, Model,
};
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn algorithms_do_not_allocate() {
    for (file, frame) in [("lwr4plus.urdf", "lwr_ee"), ("robot2.urdf", "right_lwr_ee")] {
        let model =
            Model::from_urdf_file(format!("{}/../../urdf/{file}", env!("CARGO_MANIFEST_DIR")))
                .unwrap();
        let n = model.nv();
        let mut data = Data::new(&model);
        let fid = model.frame_id(frame).unwrap();
        let mut jac = DMatrix::zeros(6, n);
        let mut q = vec![0.3; n];
        let v = vec![-0.4; n];
        let a = vec![0.7; n];
        let mut sum = 0.0;
        let run = |q: &[f64], data: &mut Data, jac: &mut DMatrix<f64>| {
            forward_kinematics(&model, data, q);
            let p = frame_placement(&model, data, fid);
            frame_jacobian(&model, data, q, fid, jac);
            let s = rnea(&model, data, q, &v, &a)[0]
                + crba(&model, data, q)[(0, 0)]
                + aba(&model, data, q, &v, &a)[0]
                + gravity_torque(&model, data, q)[0]
                + nonlinear_effects(&model, data, q, &v)[0];
            s + p.translation.x + jac[(0, 0)]
        };
        sum += run(&q, &mut data, &mut jac); // warm-up
        ALLOCS.store(0, Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        for k in 0..100 {
            q[k % n] += 0.01;
            sum += run(&q, &mut data, &mut jac);
        }
        COUNTING.with(|c| c.set(false));
        assert!(sum.is_finite());
        assert_eq!(
            ALLOCS.load(Ordering::SeqCst),
            0,
            "{file}: allocations during the algorithm calls"
        );
    }
}

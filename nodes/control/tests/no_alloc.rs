//! arm_step allocates nothing: a counting global allocator around 2000 full cycles of the LWR 4+
//! (coop_model adapter on urdf/lwr4plus.urdf, tip frame lwr_ee) with forces, motion and the platform term.

use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::kinematics::{ArmKinematics, ModelKinematics};
use nalgebra::{Isometry3, SVector, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn arm_step_does_not_allocate() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
    let mut kin = ModelKinematics::<7>::from_urdf_file(path, "lwr_ee").unwrap();
    let grasp = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [0.999, 0.0, 0.0, 0.0436]);
    let params = ArmParams::paper(0.001, grasp, 4, kin.limits()).unwrap();
    let q0 = SVector::<f64, 7>::from([0.1, 0.6, -0.1, -1.3, 0.2, 0.9, 0.1]);
    let mut state = ArmState::new(&mut kin, q0);
    let mut q = q0;
    let mut ma = coop_control::internal::MovingAverage::<6>::with_duration(0.3, 0.001);
    let sensor_in_ee = Isometry3::translation(-0.15, 0.0, 0.0);
    let mut acc = 0.0;
    let mut total = 0;
    let mut first = None;
    for k in 0..2000 {
        let t = k as f64 * 0.001;
        let inp = ArmInputs {
            q,
            wrench_sensor: Vector6::new(2.0 * t.sin(), -1.0, -7.8, 0.1, 0.05 * t.cos(), 0.0),
            sensor_in_ee,
            object_twist: Vector6::new(0.05 * t.cos(), 0.05 * t.sin(), 0.0, 0.0, 0.0, 0.01),
            platform_compensation: Vector6::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.02),
        };
        let (n, out) = allocations(|| {
            let out = arm_step(&params, &mut state, &mut kin, &inp);
            acc += ma.push(out.delta_f)[0] + out.q_r_ddot[3];
            out
        });
        q = out.q_r;
        total += n;
        if first.is_none() && n != 0 {
            first = Some(k);
        }
    }
    assert!(acc.is_finite());
    assert_eq!(
        total, 0,
        "arm_step allocated {total} times in 2000 cycles, first in cycle {first:?}"
    );
}

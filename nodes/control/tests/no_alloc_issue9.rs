//! The issue-9 per-step functions allocate nothing: a counting global allocator around 5000 steps of
//! the internal split (24) in the stiffness metric, the load-distribution target and gravity share,
//! the internal-force feedback and the grasp estimator (with dead zone, projection and convergence
//! bookkeeping all exercised).

use coop_control::grasp::GraspGeometry;
use coop_control::grasp_estimation::{
    grasp_estimation_step, GraspEstimationParams, GraspEstimationState,
};
use coop_control::impedance::ImpedanceGains;
use coop_control::internal_force_feedback::{
    internal_force_feedback_step, rotate_wrench, InternalForceFeedbackParams,
    InternalForceFeedbackState,
};
use coop_control::load_distribution::{LoadDistribution, WeightedPseudoInverse};
use coop_control::object::GraspMatrix;
use nalgebra::{UnitQuaternion, Vector3, Vector6};

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
use coop_test_support::alloc::allocations;

#[test]
fn the_counting_allocator_counts() {
    coop_test_support::alloc::assert_counts();
}

#[test]
fn issue9_steps_do_not_allocate() {
    let grasps = [
        GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([0.39, 0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([-0.39, -0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
        GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
    ];
    let gm = GraspMatrix::from_grasps(&grasps);
    let k = ImpedanceGains::paper().k;
    let split = WeightedPseudoInverse::from_stiffness(gm, &[k; 4]).unwrap();
    let load = LoadDistribution::new(gm, &[0.3, 0.2, 0.2, 0.3]).unwrap();
    let fbp = InternalForceFeedbackParams::new(0.001, 0.5, k, 0.002, 0.01).unwrap();
    let mut fbs = InternalForceFeedbackState::default();
    let mut estp = GraspEstimationParams::new(0.001, grasps[3]);
    estp.max_angle = 0.01;
    estp.max_distance = 0.005;
    estp.converged_time = 0.5;
    // this motion (0.08 m/s, 0.1 rad/s over a 0.5 s window) resolves the estimate to about 2 deg / 3 cm
    // through the 0.3 N dead zone: tolerances above that let the convergence branch run too
    estp.converged_tolerance_orientation = 0.1;
    estp.converged_tolerance_position = 0.05;
    estp.validate().unwrap();
    let mut ests = GraspEstimationState::new(&estp);
    let r = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1);

    let (mut saturated, mut projected, mut dead, mut converged) = (false, false, false, false);
    let mut acc = 0.0;
    let (n, ()) = allocations(|| {
        for step in 0..5000 {
            let t = step as f64 * 0.001;
            // large errors first (clamps, projection), then small ones (dead zone, convergence)
            let amp = if step < 2000 { 20.0 } else { 0.01 };
            let wrenches = [
                Vector6::new(amp * t.sin(), -2.0, -7.8, 0.1, 0.2, 0.0),
                Vector6::new(-1.5, 2.0, -7.9, -0.1, 0.2, 0.05),
                Vector6::new(0.5, -1.0, -8.0, 0.1, -0.2, 0.0),
                Vector6::new(amp, 1.0, -7.7, 0.0, 0.1, -0.05),
            ];
            let f_obj = gm.object_wrench(&wrenches);
            let weight = Vector6::new(0.0, 0.0, -3.2 * 9.81, 0.0, 0.0, 0.0);
            let f_int = split.internal_of(3, &wrenches[3], &f_obj);
            let target = load.internal_target_of(3, &split, &weight);
            let hg = load.gravity_load(3, 3.2, &Vector3::new(0.0, 0.0, -9.81));
            let all = split.internal(&wrenches);
            let e = if step < 2000 {
                f_int - target
            } else {
                Vector6::repeat(0.001)
            };
            let fo = internal_force_feedback_step(
                &fbp,
                &mut fbs,
                &rotate_wrench(&r, &e),
                &Vector6::zeros(),
            );
            let twist = Vector6::new(0.08, 0.02 * t.cos(), 0.0, 0.0, 0.0, 0.1);
            let go = grasp_estimation_step(&estp, &mut ests, &twist, &e);
            saturated |= fo.saturated;
            projected |= go.projected;
            dead |= go.in_dead_zone;
            converged |= go.converged;
            acc += fo.twist[0] + go.estimate.rho[0] + hg[2] + all[1][0];
        }
    });
    assert!(acc.is_finite());
    assert!(
        saturated && projected && dead && converged,
        "all branches exercised"
    );
    assert_eq!(n, 0, "{n} allocations in 5000 steps");
}

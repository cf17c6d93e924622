//! `control/arm_step`: one whole control cycle of one LWR 4+ arm (coop_model adapter on
//! urdf/lwr4plus.urdf, tip frame lwr_ee): wrench transform, gravity compensation, impedance (28),
//! (5), (33), (34), CLIK (15) with adaptive damping and SNS limits.
//! Issue-9 components, per step of one arm on the paper's 4-arm grasp:
//! `control/internal_force_feedback` (internal part (24) in the stiffness metric from the net object
//! wrench + the integral step), `control/grasp_estimation` (one estimator update),
//! `control/load_distribution` (gravity share + internal target of one arm),
//! `control/internal_split_4arms` (internal parts of all four arms), and the configuration-time
//! `control/object_impedance` (object impedance -> four block-diagonal arm impedances).

use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::grasp_estimation::{
    grasp_estimation_step, GraspEstimationParams, GraspEstimationState,
};
use coop_control::impedance::ImpedanceGains;
use coop_control::internal_force_feedback::{
    internal_force_feedback_step, InternalForceFeedbackParams, InternalForceFeedbackState,
};
use coop_control::kinematics::{ArmKinematics, ModelKinematics};
use coop_control::load_distribution::{LoadDistribution, WeightedPseudoInverse};
use coop_control::object::GraspMatrix;
use coop_control::object_impedance::{arm_impedances_from_object, ObjectImpedance};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, SVector, Vector3, Vector6};

fn paper_grasps() -> [GraspGeometry; 4] {
    [
        GraspGeometry::from_paper([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([0.39, 0.24, 0.0], [0.0, 0.0, 0.0, 1.0]),
        GraspGeometry::from_paper([-0.39, -0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
        GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]),
    ]
}

fn bench_issue9(c: &mut Criterion) {
    let grasps = paper_grasps();
    let gm = GraspMatrix::from_grasps(&grasps);
    let k = ImpedanceGains::paper().k;
    let split = WeightedPseudoInverse::from_stiffness(gm, &[k; 4]).unwrap();
    let load = LoadDistribution::new(gm, &[0.3, 0.2, 0.2, 0.3]).unwrap();
    let fbp = InternalForceFeedbackParams::new(0.001, 0.5, k, 0.05, 0.1).unwrap();
    let mut fbs = InternalForceFeedbackState::default();
    let estp = GraspEstimationParams::new(0.001, grasps[3]);
    estp.validate().unwrap();
    let mut ests = GraspEstimationState::new(&estp);
    let mut wrenches = [
        Vector6::new(1.0, -2.0, -7.8, 0.1, 0.2, 0.0),
        Vector6::new(-1.5, 2.0, -7.9, -0.1, 0.2, 0.05),
        Vector6::new(0.5, -1.0, -8.0, 0.1, -0.2, 0.0),
        Vector6::new(0.2, 1.0, -7.7, 0.0, 0.1, -0.05),
    ];
    let weight = Vector6::new(0.0, 0.0, -3.2 * 9.81, 0.0, 0.0, 0.0);
    let mut k_iter: u64 = 0;
    let mut g = c.benchmark_group("control");
    g.bench_function("internal_force_feedback", |b| {
        b.iter(|| {
            k_iter += 1;
            wrenches[3][0] = 0.2 + 1e-3 * (k_iter % 1000) as f64;
            let f_obj = gm.object_wrench(black_box(&wrenches));
            let f_int = split.internal_of(3, &wrenches[3], &f_obj);
            let target = load.internal_target_of(3, &split, &weight);
            if k_iter.is_multiple_of(100_000) {
                fbs.reset();
            }
            black_box(internal_force_feedback_step(&fbp, &mut fbs, &f_int, &target).twist)
        })
    });
    g.bench_function("grasp_estimation", |b| {
        b.iter(|| {
            k_iter += 1;
            if k_iter.is_multiple_of(100_000) {
                ests = GraspEstimationState::new(&estp);
            }
            let t = (k_iter % 20_000) as f64 * 0.001;
            let twist = Vector6::new(0.08 * t.cos(), 0.08 * t.sin(), 0.0, 0.0, 0.0, 0.05);
            let e = Vector6::new(-1.2, 0.4 * t.sin(), 0.1, 0.02, -0.01, 0.05);
            black_box(
                grasp_estimation_step(&estp, &mut ests, black_box(&twist), black_box(&e)).estimate,
            )
        })
    });
    g.bench_function("load_distribution", |b| {
        b.iter(|| {
            k_iter += 1;
            let gz = -9.81 + 1e-6 * (k_iter % 1000) as f64;
            let g_o = Vector3::new(0.01, -0.02, gz);
            let hg = load.gravity_load(3, black_box(3.2), &g_o);
            let w = Vector6::new(g_o.x * 3.2, g_o.y * 3.2, g_o.z * 3.2, 0.0, 0.0, 0.0);
            black_box(hg + load.internal_target_of(3, &split, &w))
        })
    });
    g.bench_function("internal_split_4arms", |b| {
        b.iter(|| {
            k_iter += 1;
            wrenches[0][1] = -2.0 + 1e-3 * (k_iter % 1000) as f64;
            black_box(split.internal(black_box(&wrenches)))
        })
    });
    let want = ObjectImpedance::isotropic(24.0, 8.0, 800.0, 250.0, 800.0, 250.0);
    g.bench_function("object_impedance", |b| {
        b.iter(|| {
            black_box(
                arm_impedances_from_object(black_box(&grasps), black_box(&want), &[1.0; 4], 1e-9)
                    .unwrap()
                    .arms[3]
                    .k,
            )
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
    let mut kin = ModelKinematics::<7>::from_urdf_file(path, "lwr_ee").unwrap();
    let grasp = GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0]);
    let params = ArmParams::paper(0.001, grasp, 4, kin.limits()).unwrap();
    let q0 = SVector::<f64, 7>::from([0.1, 0.6, -0.1, -1.3, 0.2, 0.9, 0.1]);
    let state0 = ArmState::new(&mut kin, q0);
    let mut state = state0;
    let mut k: u64 = 0;
    let mut inp = ArmInputs {
        q: q0,
        wrench_sensor: Vector6::new(1.5, -1.0, -7.8, 0.1, 0.05, 0.0),
        sensor_in_ee: Isometry3::translation(-0.15, 0.0, 0.0),
        object_twist: Vector6::zeros(),
        platform_compensation: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.002),
    };
    let mut g = c.benchmark_group("control");
    g.bench_function("arm_step", |b| {
        b.iter(|| {
            // a 2 s circle of the object (1.6 cm radius) and a slowly turning platform: the arm stays
            // in its workspace however many iterations criterion runs; restart every 20 s of control time
            let t = (k % 20_000) as f64 * 0.001;
            if k.is_multiple_of(20_000) {
                state = state0;
                inp.q = q0;
            }
            k += 1;
            let w = std::f64::consts::PI;
            inp.object_twist[0] = 0.05 * (w * t).cos();
            inp.object_twist[1] = 0.05 * (w * t).sin();
            let out = arm_step(&params, &mut state, &mut kin, black_box(&inp));
            inp.q = out.q_r;
            black_box(out.q_r_dot)
        })
    });
    g.finish();
}

criterion_group!(benches, bench, bench_issue9);
criterion_main!(benches);

//! `control/arm_step`: one whole control cycle of one LWR 4+ arm (coop_model adapter on
//! urdf/lwr4plus.urdf, tip frame lwr_ee): wrench transform, gravity compensation, impedance (28),
//! (5), (33), (34), CLIK (15) with adaptive damping and SNS limits.

use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::grasp::GraspGeometry;
use coop_control::kinematics::{ArmKinematics, ModelKinematics};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, SVector, Vector6};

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

criterion_group!(benches, bench);
criterion_main!(benches);

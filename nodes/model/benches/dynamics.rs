//! Criterion benches of the 1 kHz path on the LWR 4+ model.

use coop_model::{aba, crba, frame_jacobian, rnea, Data, Model};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;

fn lwr() -> Model {
    Model::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../urdf/lwr4plus.urdf"
    ))
    .expect("lwr4plus.urdf")
}

const Q: [f64; 7] = [0.3, -0.7, 1.1, 1.4, -0.5, 0.9, -1.2];
const V: [f64; 7] = [0.5, -0.2, 0.8, -1.0, 0.3, 0.6, -0.4];
const A: [f64; 7] = [1.0, 0.4, -0.3, 0.2, -0.9, 0.5, 0.7];

fn dynamics(c: &mut Criterion) {
    let model = lwr();
    let mut data = Data::new(&model);
    let mut g = c.benchmark_group("dynamics");
    g.bench_function("rnea_lwr4plus", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut data,
                black_box(&Q),
                black_box(&V),
                black_box(&A),
            )[0]
        })
    });
    g.bench_function("crba_lwr4plus", |b| {
        b.iter(|| crba(&model, &mut data, black_box(&Q))[(0, 0)])
    });
    g.bench_function("aba_lwr4plus", |b| {
        b.iter(|| {
            aba(
                &model,
                &mut data,
                black_box(&Q),
                black_box(&V),
                black_box(&A),
            )[0]
        })
    });
    g.finish();
}

fn kinematics(c: &mut Criterion) {
    let model = lwr();
    let mut data = Data::new(&model);
    let ee = model.frame_id("lwr_ee").expect("lwr_ee");
    let mut j = DMatrix::zeros(6, model.nv());
    let mut g = c.benchmark_group("kinematics");
    g.bench_function("fk_jacobian_lwr4plus", |b| {
        b.iter(|| {
            frame_jacobian(&model, &mut data, black_box(&Q), ee, &mut j);
            j[(0, 0)]
        })
    });
    g.finish();
}

criterion_group!(benches, dynamics, kinematics);
criterion_main!(benches);

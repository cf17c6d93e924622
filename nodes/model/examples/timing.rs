//! Best-of-batches timing of the algorithms on the LWR 4+ (robust to a loaded machine; the criterion
//! benches in benches/ are the reference measurement). `cargo run --release --example timing -p coop_model`

use coop_model::{aba, crba, frame_jacobian, rnea, Data, Model};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::time::Instant;

fn best_of(mut f: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    for _ in 0..200 {
        let t = Instant::now();
        for _ in 0..1000 {
            sink += f();
        }
        best = best.min(t.elapsed().as_secs_f64() / 1000.0);
    }
    black_box(sink);
    best * 1e9
}

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
    let model = Model::from_urdf_file(path).expect("lwr4plus.urdf");
    let mut d = Data::new(&model);
    let q = [0.3, -0.7, 1.1, 1.4, -0.5, 0.9, -1.2];
    let v = [0.5, -0.2, 0.8, -1.0, 0.3, 0.6, -0.4];
    let a = [1.0, 0.4, -0.3, 0.2, -0.9, 0.5, 0.7];
    let ee = model.frame_id("lwr_ee").unwrap();
    let mut j = DMatrix::zeros(6, 7);
    println!(
        "rnea        {:7.1} ns",
        best_of(|| rnea(&model, &mut d, black_box(&q), &v, &a)[0])
    );
    println!(
        "crba        {:7.1} ns",
        best_of(|| crba(&model, &mut d, black_box(&q))[(0, 0)])
    );
    println!(
        "aba         {:7.1} ns",
        best_of(|| aba(&model, &mut d, black_box(&q), &v, &a)[0])
    );
    println!(
        "fk+jacobian {:7.1} ns",
        best_of(|| {
            frame_jacobian(&model, &mut d, black_box(&q), ee, &mut j);
            j[(0, 0)]
        })
    );
}

//! Criterion bench `sim/step_paper_setup`: one 1 ms step of the paper's world (4 arms, 2 platforms, object).

use coop_world::{JointReference, World, WorldConfig};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn step_paper_setup(c: &mut Criterion) {
    let mut w = World::new(&WorldConfig::paper_team()).expect("paper world");
    let refs: Vec<JointReference> = (0..w.num_arms())
        .map(|i| w.hold_reference(i).clone())
        .collect();
    let cmd = vec![Vector3::new(0.01, 0.0, 0.0), Vector3::new(-0.01, 0.0, 0.0)];
    let mut group = c.benchmark_group("sim");
    group.bench_function("step_paper_setup", |b| {
        b.iter(|| {
            w.step(std::hint::black_box(&refs), std::hint::black_box(&cmd))
                .unwrap();
        })
    });
    group.finish();
}

criterion_group!(benches, step_paper_setup);
criterion_main!(benches);

//! CDR encode/decode of the messages on the 1 kHz path, and bag write throughput.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};

use coop_msgs::bag::{BagOptions, BagWriter, QosProfile};
use coop_msgs::geometry_msgs::WrenchStamped;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_msgs::{from_cdr, to_cdr_into};

fn joint_state() -> JointState {
    JointState {
        name: (1..=7).map(|j| format!("arm1_joint{j}")).collect(),
        position: vec![0.1; 7],
        velocity: vec![0.2; 7],
        effort: vec![0.3; 7],
        ..Default::default()
    }
}

fn reference() -> JointTrajectory {
    JointTrajectory {
        joint_names: (1..=7).map(|j| format!("arm1_joint{j}")).collect(),
        points: vec![JointTrajectoryPoint {
            positions: vec![0.1; 7],
            velocities: vec![0.2; 7],
            accelerations: vec![0.3; 7],
            ..Default::default()
        }],
        ..Default::default()
    }
}

fn cdr(c: &mut Criterion) {
    let mut buf = Vec::with_capacity(1024);
    let js = joint_state();
    c.bench_function("to_cdr_into JointState (7 joints)", |b| {
        b.iter(|| to_cdr_into(black_box(&js), &mut buf).unwrap())
    });
    to_cdr_into(&js, &mut buf).unwrap();
    let bytes = buf.clone();
    c.bench_function("from_cdr JointState (7 joints)", |b| {
        b.iter(|| from_cdr::<JointState>(black_box(&bytes)).unwrap())
    });
    let r = reference();
    c.bench_function("to_cdr_into JointTrajectory (1 point, 7 joints)", |b| {
        b.iter(|| to_cdr_into(black_box(&r), &mut buf).unwrap())
    });
    let w = WrenchStamped::default();
    c.bench_function("to_cdr_into WrenchStamped", |b| {
        b.iter(|| to_cdr_into(black_box(&w), &mut buf).unwrap())
    });
}

fn bag(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("coop_msgs_bench_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut bag = BagWriter::create_with(&dir, BagOptions::default()).unwrap();
    let id = bag
        .add_typed_topic::<JointState>("/arm1/joint_states", &[QosProfile::reliable(10)])
        .unwrap();
    let mut bytes = Vec::new();
    to_cdr_into(&joint_state(), &mut bytes).unwrap();
    let mut t = 0u64;
    let mut g = c.benchmark_group("bag");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("write JointState (zstd chunks)", |b| {
        b.iter(|| {
            t += 1_000_000;
            bag.write_id(id, t, t, black_box(&bytes)).unwrap()
        })
    });
    g.finish();
    bag.finish().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, cdr, bag);
criterion_main!(benches);

//! Loaned messages against plain clones on the in-memory path: one publish + receive by each
//! of 1 or 3 subscriber nodes of one container, for a JointState (7 names, 7 positions, 7
//! velocities) and a one-point JointTrajectory, the message kept by the publishing node.
//! - `clone`: `publish(out.clone())`, the subscribers drop what they receive (the old way:
//!   every copy allocates its strings and vectors, every drop frees them);
//! - `loan`: `publish_from(&out)` (a loaned message overwritten by `clone_from`) and the
//!   subscribers `recycle` (no allocation in the steady state: tests/loan.rs).
//!
//! `cargo bench -p coop_runtime --bench loan`. ROS domain 49 (no DDS traffic: no reader
//! outside the container).

use coop_msgs::sensor_msgs::JointState;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::{qos, Container, Message, Publisher, Subscription};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn container() -> Container {
    coop_test_support::runtime::loopback_container(49)
}

fn names() -> Vec<String> {
    (1..=7).map(|i| format!("right_lwr_a{i}_joint")).collect()
}

fn joint_state() -> JointState {
    let mut m = JointState {
        name: names(),
        position: (0..7).map(|j| 0.1 * j as f64).collect(),
        velocity: vec![0.01; 7],
        ..Default::default()
    };
    m.header.frame_id = "robot2/base_link".into();
    m
}

fn trajectory() -> JointTrajectory {
    JointTrajectory {
        joint_names: names(),
        points: vec![JointTrajectoryPoint {
            positions: (0..7).map(|j| 0.1 * j as f64).collect(),
            velocities: vec![0.01; 7],
            ..Default::default()
        }],
        ..Default::default()
    }
}

fn graph<T: Message>(c: &Container, topic: &str, n: usize) -> (Publisher<T>, Vec<Subscription<T>>) {
    let tag = topic.rsplit('/').next().unwrap_or("t");
    let p = c.node(&format!("talker_{tag}")).build().unwrap();
    let subs = (0..n)
        .map(|i| {
            c.node(&format!("listener_{tag}_{i}"))
                .build()
                .unwrap()
                .subscription::<T>(topic, qos::sensor_data())
                .unwrap()
        })
        .collect();
    (p.publisher::<T>(topic, qos::sensor_data()).unwrap(), subs)
}

fn bench_type<T: Message + Default>(c: &mut Criterion, cont: &Container, name: &str, out: T) {
    let mut g = c.benchmark_group(format!("loan_{name}"));
    for n in [1usize, 3] {
        let (publ, subs) = graph::<T>(cont, &format!("/bench_loan/{name}_clone_{n}"), n);
        g.bench_with_input(BenchmarkId::new("clone", n), &n, |b, _| {
            b.iter(|| {
                publ.publish(out.clone()).unwrap();
                for s in &subs {
                    drop(std::hint::black_box(s.try_recv().unwrap()));
                }
            })
        });
        let (publ, subs) = graph::<T>(cont, &format!("/bench_loan/{name}_loan_{n}"), n);
        g.bench_with_input(BenchmarkId::new("loan", n), &n, |b, _| {
            b.iter(|| {
                publ.publish_from(&out).unwrap();
                for s in &subs {
                    s.recycle(std::hint::black_box(s.try_recv().unwrap()));
                }
            })
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let cont = container();
    bench_type(c, &cont, "joint_state", joint_state());
    bench_type(c, &cont, "joint_trajectory", trajectory());
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! What one hop costs: in memory between two nodes of one container (the composed case)
//! against DDS between two containers (two participants on loopback), and the parameter
//! read of the control loop.

use std::time::Duration;

use coop_msgs::geometry_msgs::WrenchStamped;
use coop_runtime::params::Param;
use coop_runtime::{qos, Container};
use criterion::{criterion_group, criterion_main, Criterion};

fn container(domain: u16) -> Container {
    coop_test_support::runtime::loopback_container(domain)
}

fn domain() -> u16 {
    200 + (std::process::id() % 30) as u16
}

fn bench(c: &mut Criterion) {
    let d = domain();
    let ca = container(d);
    let a = ca
        .node("a")
        .declare(Param::f64("stiffness", 200.0))
        .build()
        .unwrap();
    let b = ca.node("b").build().unwrap();

    let k = a.param::<f64>("stiffness").unwrap();
    c.bench_function("param_cell_get_f64", |bn| {
        bn.iter(|| std::hint::black_box(k.get()))
    });

    let publ = a
        .publisher::<WrenchStamped>("/bench_local", qos::sensor_data())
        .unwrap();
    let sub = b
        .subscription::<WrenchStamped>("/bench_local", qos::sensor_data())
        .unwrap();
    let w = WrenchStamped::default();
    c.bench_function("hop_in_memory_wrench_publish_recv", |bn| {
        bn.iter(|| {
            publ.publish(w.clone()).unwrap();
            sub.try_recv().unwrap()
        })
    });

    let cb = container(d);
    let nb = cb.node("remote").build().unwrap();
    let rsub = nb
        .subscription::<WrenchStamped>("/bench_dds", qos::reliable_state())
        .unwrap();
    let rpub = a
        .publisher::<WrenchStamped>("/bench_dds", qos::reliable_state())
        .unwrap();
    // Wait (bounded) for discovery.
    let mut matched = false;
    for _ in 0..200 {
        rpub.publish(w.clone()).unwrap();
        if rsub.recv_timeout(Duration::from_millis(50)).is_some() {
            matched = true;
            break;
        }
    }
    assert!(
        matched,
        "the two participants did not discover each other in 10 s"
    );
    while rsub.try_recv().is_some() {}
    c.bench_function("hop_dds_two_participants_wrench_publish_recv", |bn| {
        bn.iter(|| {
            rpub.publish(w.clone()).unwrap();
            rsub.recv_timeout(Duration::from_secs(1))
                .expect("reliable DDS delivery")
        })
    });
    ca.close(Duration::from_millis(10));
    cb.close(Duration::from_millis(10));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);

//! What thread wake-ups cost on the in-memory path, and what [`Batch`] and [`WaitSet`] save.
//!
//! - `step_4_inputs_*`: one "sim" thread hands 4 messages of a step to one node thread that
//!   waits for all 4 in `select!` and answers; per iteration one step. `plain`: each publish
//!   may wake the node (it runs, takes one message, sleeps again); `batch`: the 4 publishes in
//!   one [`Batch`], handed over back to back.
//! - `gather_4_answers_*`: the sim pokes 4 node threads (one message each, in one batch) and
//!   waits for their 4 answers; `select`: woken for each answer; `wait_set`: woken once, by
//!   the last ([`WaitSet::wait_all`]).

use std::time::{Duration, Instant};

use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, select, Batch, Container, NodeHandle, WaitSet};
use criterion::{criterion_group, criterion_main, Criterion};

fn container() -> Container {
    coop_test_support::runtime::loopback_container(230 - (std::process::id() % 20) as u16)
}

fn stamp(k: u64) -> Header {
    Header {
        stamp: coop_msgs::builtin_interfaces::Time {
            sec: 0,
            nanosec: k as u32,
        },
        frame_id: String::new(),
    }
}

/// A node thread that waits for inputs `/in0..in{n}` of each step and answers on `/ack`.
fn spawn_gatherer(node: NodeHandle, n: usize) {
    let subs: Vec<_> = (0..n)
        .map(|i| {
            node.subscription::<Header>(&format!("/in{i}"), qos::reliable_state())
                .unwrap()
        })
        .collect();
    let ack = node
        .publisher::<Header>("/ack", qos::reliable_state())
        .unwrap();
    let stop = node.shutdown().clone();
    std::thread::spawn(move || {
        let mut sel = crossbeam_channel::Select::new();
        for s in &subs {
            sel.recv(s.receiver());
        }
        let stop_i = sel.recv(stop.receiver());
        let mut have = vec![u32::MAX; n];
        loop {
            let op = sel.select();
            let i = op.index();
            if i == stop_i {
                let _ = op.recv(stop.receiver());
                return;
            }
            let Ok(m) = op.recv(subs[i].receiver()) else {
                return;
            };
            have[i] = m.stamp.nanosec;
            if have.iter().all(|&k| k == m.stamp.nanosec) {
                ack.publish(m).unwrap();
            }
        }
    });
}

fn bench(c: &mut Criterion) {
    let ct = container();
    let sim = ct.node("sim").build().unwrap();
    let pubs: Vec<_> = (0..4)
        .map(|i| {
            sim.publisher::<Header>(&format!("/in{i}"), qos::reliable_state())
                .unwrap()
        })
        .collect();
    let ack = sim
        .subscription::<Header>("/ack", qos::reliable_state())
        .unwrap();
    spawn_gatherer(ct.node("gatherer").build().unwrap(), 4);
    let mut k = 0u64;
    let mut step = |batch: bool| {
        k += 1;
        let _b = batch.then(Batch::begin);
        for p in &pubs {
            p.publish(stamp(k)).unwrap();
        }
        drop(_b);
        let a = ack.recv_timeout(Duration::from_secs(5)).expect("answer");
        assert_eq!(a.stamp.nanosec, k as u32);
    };
    c.bench_function("step_4_inputs_plain", |b| b.iter(|| step(false)));
    c.bench_function("step_4_inputs_batch", |b| b.iter(|| step(true)));
    ct.shutdown().trigger();

    // 4 workers, each answers its poke on its own topic.
    let ct = container();
    let sim = ct.node("sim").build().unwrap();
    let poke = sim
        .publisher::<Header>("/poke", qos::reliable_state())
        .unwrap();
    let answers: Vec<_> = (0..4)
        .map(|i| {
            sim.subscription::<Header>(&format!("/answer{i}"), qos::reliable_state())
                .unwrap()
        })
        .collect();
    let ws = WaitSet::new();
    let mask = answers.iter().fold(0, |m, s| m | s.wake_in(&ws).unwrap());
    for i in 0..4 {
        let node = ct.node(&format!("worker{i}")).build().unwrap();
        let sub = node
            .subscription::<Header>("/poke", qos::reliable_state())
            .unwrap();
        let publ = node
            .publisher::<Header>(&format!("/answer{i}"), qos::reliable_state())
            .unwrap();
        let stop = node.shutdown().clone();
        std::thread::spawn(move || loop {
            select! {
                recv(stop.receiver()) -> _ => return,
                recv(sub.receiver()) -> m => match m {
                    Ok(m) => publ.publish(m).unwrap(),
                    Err(_) => return,
                },
            }
        });
    }
    let mut k = 0u64;
    let mut gather = |use_ws: bool| {
        k += 1;
        ws.clear();
        poke.publish(stamp(k)).unwrap();
        if use_ws {
            let deadline = Instant::now() + Duration::from_secs(5);
            assert!(ws.wait_all(mask, deadline, Duration::from_secs(1), || false));
            for a in &answers {
                assert_eq!(a.try_recv().expect("answer").stamp.nanosec, k as u32);
            }
        } else {
            let mut sel = crossbeam_channel::Select::new();
            for a in &answers {
                sel.recv(a.receiver());
            }
            let mut got = 0;
            while got < 4 {
                let op = sel.select_timeout(Duration::from_secs(5)).expect("answer");
                let i = op.index();
                let m = op.recv(answers[i].receiver()).unwrap();
                assert_eq!(m.stamp.nanosec, k as u32);
                got += 1;
            }
        }
    };
    c.bench_function("gather_4_answers_select", |b| b.iter(|| gather(false)));
    c.bench_function("gather_4_answers_wait_set", |b| b.iter(|| gather(true)));
    ct.shutdown().trigger();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);

//! Same-host datagram batching (third_party/rustdds/PATCHED.md, eighth change): the messages one event-loop
//! pass sends to one loopback destination leave as one UDP datagram. Two containers (two participants) on
//! loopback; container A publishes a burst on six topics per round and waits until B has the round, as the
//! sim bridge publishes a step's joint states, wrenches, clock and twist to a robot.
//! - every sample of every topic arrives, in order and intact, with sizes that fill and overflow a batch
//!   (10 B to 20 kB: the 16 KiB bound and a sample larger than the bound on its own);
//! - the burst of six small samples takes fewer UDP datagrams than samples (this host's UDP counters,
//!   /proc/net/snmp: the kernel's count, not ours): unbatched it is six or more per round.
//!
//! ROS_DOMAIN_ID 85 (fixed, this test only).

#[path = "integration/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use coop_msgs::std_msgs::Header;
use coop_runtime::qos;
use coop_runtime::Container;

const DOMAIN: u16 = 85;
const TOPICS: usize = 6;

fn container() -> Container {
    coop_test_support::runtime::loopback_container(DOMAIN)
}

/// UDP datagrams received by this host so far (`Udp: InDatagrams` of /proc/net/snmp).
fn udp_in_datagrams() -> u64 {
    let t = std::fs::read_to_string("/proc/net/snmp").expect("/proc/net/snmp");
    let mut lines = t.lines().filter(|l| l.starts_with("Udp:"));
    let (names, values) = (lines.next().unwrap(), lines.next().unwrap());
    let i = names
        .split_whitespace()
        .position(|n| n == "InDatagrams")
        .unwrap();
    values.split_whitespace().nth(i).unwrap().parse().unwrap()
}

fn sample(round: i32, topic: usize, len: usize) -> Header {
    let mut h = common::stamp(round);
    h.stamp.nanosec = topic as u32;
    h.frame_id = std::iter::repeat_n(char::from(b'a' + topic as u8), len).collect();
    h
}

/// Publishes `rounds` bursts (one sample per topic, sizes `lens`) and returns, per topic, the rounds B
/// received, and the UDP datagrams the host received meanwhile.
fn bursts(tag: &str, lens: [usize; TOPICS], rounds: i32) -> (Vec<Vec<i32>>, u64) {
    let (ca, cb) = (container(), container());
    let a = ca.node(&format!("batch_a_{tag}")).build().unwrap();
    let b = cb.node(&format!("batch_b_{tag}")).build().unwrap();
    let q = qos::reliable_state().history(coop_runtime::qos::History::KeepLast { depth: 1000 });
    let pubs: Vec<_> = (0..TOPICS)
        .map(|k| {
            a.publisher::<Header>(&format!("/dds_test/batch_{tag}_{k}"), q.clone())
                .unwrap()
        })
        .collect();
    let subs: Vec<_> = (0..TOPICS)
        .map(|k| {
            b.subscription::<Header>(&format!("/dds_test/batch_{tag}_{k}"), q.clone())
                .unwrap()
        })
        .collect();
    // Matching: round -1 on every topic until B has one on each (a loaded machine: up to 120 s).
    let t0 = Instant::now();
    let mut seen = [false; TOPICS];
    while !seen.iter().all(|s| *s) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "{tag}: not matched within 120 s: {seen:?}"
        );
        for (k, p) in pubs.iter().enumerate() {
            if !seen[k] {
                p.publish(sample(-1, k, 1)).unwrap();
            }
        }
        std::thread::sleep(Duration::from_millis(50));
        for (k, s) in subs.iter().enumerate() {
            while s.try_recv().is_some() {
                seen[k] = true;
            }
        }
    }
    std::thread::sleep(Duration::from_millis(200));
    for s in &subs {
        while s.try_recv().is_some() {}
    }

    let mut got: Vec<Vec<i32>> = vec![vec![]; TOPICS];
    let before = udp_in_datagrams();
    for round in 0..rounds {
        for (k, p) in pubs.iter().enumerate() {
            p.publish(sample(round, k, lens[k])).unwrap();
        }
        let end = Instant::now() + Duration::from_secs(30);
        for (k, s) in subs.iter().enumerate() {
            while got[k].last() != Some(&round) && Instant::now() < end {
                if let Some(m) = s.recv_timeout(Duration::from_millis(100)) {
                    if m.stamp.sec >= 0 {
                        assert_eq!(
                            m,
                            sample(m.stamp.sec, k, lens[k]),
                            "{tag}: topic {k} intact"
                        );
                        got[k].push(m.stamp.sec);
                    }
                }
            }
        }
    }
    (got, udp_in_datagrams() - before)
}

#[test]
fn batched_datagrams_deliver_every_sample_in_order_and_take_fewer_datagrams_than_samples() {
    let rounds = 300;
    let all: Vec<i32> = (0..rounds).collect();

    // Sizes that share a batch, fill it past the 16 KiB bound and exceed it alone.
    let (got, _) = bursts("mixed", [10, 100, 1000, 5000, 12_000, 20_000], rounds);
    for (k, g) in got.iter().enumerate() {
        assert_eq!(g, &all, "mixed sizes: topic {k} got every round in order");
    }

    // Six small samples per round.
    let (got, datagrams) = bursts("small", [10, 20, 40, 60, 80, 100], rounds);
    for (k, g) in got.iter().enumerate() {
        assert_eq!(g, &all, "small: topic {k} got every round in order");
    }
    let per_round = datagrams as f64 / rounds as f64;
    eprintln!(
        "{datagrams} UDP datagrams for {rounds} rounds of {TOPICS} samples: {per_round:.2} per round"
    );
    assert!(
        per_round < TOPICS as f64,
        "{per_round:.2} datagrams per round of {TOPICS} samples: the samples of a round are not batched"
    );
}

//! A reliable DDS hop between two containers (two participants) keeps delivering every sample in order
//! with the vendored rustdds's piggybacked HEARTBEAT carrying the final flag (third_party/rustdds/PATCHED.md,
//! third change: readers no longer ACKNACK every sample; acknowledgements come from the periodic HEARTBEAT).
//! Both directions at once (ping and pong, as `coop-bench hop` runs them), 1000 samples each, published at
//! about 1 kHz; the queue is deep enough that keep-last never drops, so any loss would be DDS's.
//! ROS_DOMAIN_ID 46 (fixed, this test only).

#[path = "integration/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use common::stamp;
use coop_msgs::std_msgs::Header;
use coop_runtime::qos::{self, History};
use coop_runtime::Container;

const DOMAIN: u16 = 46;
const N: i32 = 1000;

fn container() -> Container {
    coop_test_support::runtime::loopback_container(DOMAIN)
}

#[test]
fn every_reliable_sample_crosses_in_order_both_ways() {
    let deep = qos::reliable_state().history(History::KeepLast { depth: 4000 });
    let (ca, cb) = (container(), container());
    let a = ca.node("hop_a").build().unwrap();
    let b = cb.node("hop_b").build().unwrap();
    let ping = a
        .publisher::<Header>("/dds_test/ping", deep.clone())
        .unwrap();
    let ping_in = b
        .subscription::<Header>("/dds_test/ping", deep.clone())
        .unwrap();
    let pong = b
        .publisher::<Header>("/dds_test/pong", deep.clone())
        .unwrap();
    let pong_in = a.subscription::<Header>("/dds_test/pong", deep).unwrap();

    // Matching: negative stamps until one comes back both ways (a loaded machine: up to 120 s).
    let t0 = Instant::now();
    let mut matched = false;
    while t0.elapsed() < Duration::from_secs(120) {
        ping.publish(stamp(-1)).unwrap();
        if let Some(m) = ping_in.recv_timeout(Duration::from_millis(50)) {
            pong.publish(m).unwrap();
        }
        if pong_in.recv_timeout(Duration::from_millis(50)).is_some() {
            matched = true;
            break;
        }
    }
    assert!(matched, "the two containers did not match within 120 s");

    // The echo: a thread in b republishes every ping. It returns its writer with its results, so the
    // writer lives until the join, after the last pong was received: a writer dropped right after its
    // last sample can never repair that sample's lost datagram (the test lost its last pong so, 1 run
    // in a few, for 120 s).
    let echo = std::thread::spawn(move || {
        let mut got = vec![];
        let end = Instant::now() + Duration::from_secs(120);
        while (got.len() as i32) < N && Instant::now() < end {
            if let Some(m) = ping_in.recv_timeout(Duration::from_millis(100)) {
                if m.stamp.sec >= 0 {
                    got.push(m.stamp.sec);
                    pong.publish(m).unwrap();
                }
            }
        }
        (got, pong)
    });
    for k in 0..N {
        ping.publish(stamp(k)).unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut back = vec![];
    let end = Instant::now() + Duration::from_secs(120);
    while (back.len() as i32) < N && Instant::now() < end {
        if let Some(m) = pong_in.recv_timeout(Duration::from_millis(100)) {
            if m.stamp.sec >= 0 {
                back.push(m.stamp.sec);
            }
        }
    }
    let (got, _pong) = echo.join().unwrap();
    let want: Vec<i32> = (0..N).collect();
    assert_eq!(got, want, "pings lost or out of order");
    assert_eq!(back, want, "pongs lost or out of order");
    assert_eq!(pong_in.dropped(), 0);
}

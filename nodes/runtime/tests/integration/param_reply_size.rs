//! Large parameter-service replies reach rclpy (Fast DDS): a `ros2 param dump`-style
//! GetParameters for every parameter of a node with many array parameters, whose reply is
//! larger than one 1500-byte-MTU datagram, and a small reply after it. Every wait is bounded.
//!
//! Background: rustdds 0.15.1 as published sends a sample larger than its per-reader datagram
//! budget (1452 bytes when the Fast DDS reader advertises an Ethernet-MTU unicast address, as
//! rmw_fastrtps does even with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) as DATA_FRAG with
//! 256-byte fragments, several per submessage. Fast DDS never delivers it (no NACK_FRAG
//! either); rustdds resends it every 100 ms, and since the reliable response reader delivers
//! in order, every later reply to that client stalls behind it: `ros2 param dump` on an arm
//! node (24 parameters) hung. The workspace builds rustdds from third_party/rustdds with
//! third_party/rustdds/patches/0001-local-address-mtu.patch applied (a peer at one of this host's
//! own addresses gets the loopback MTU, the kernel routes it over `lo`), so same-host replies up
//! to one UDP datagram (~64 KB) go unfragmented. Replies larger than that still fragment
//! (not reached by any node of the suite: an arm node's full dump is about 4 kB).

use crate::common;

use std::time::Duration;

use common::{domain, python_peer, spawn_demo};
use serde_json::Value;

/// Runs tests/python/runtime_bigparams.py against `/demo` on domain `d`.
fn big_get(d: u16) -> Value {
    python_peer(
        d,
        "runtime_bigparams.py",
        &["--node", "/demo", "--timeout", "20"],
        Duration::from_secs(90),
    )
}

fn check(index: u16, extra_params: usize, extra_len: usize, min_bytes: u64) {
    let d = domain(index);
    let n = extra_params.to_string();
    let l = extra_len.to_string();
    let mut demo = spawn_demo(d, &["--extra-params", &n, "--extra-len", &l]);
    assert!(
        demo.wait_for_log("demo up", Duration::from_secs(20)),
        "demo did not start: {}",
        demo.log()
    );
    let r = big_get(d);
    eprintln!("{extra_params} extra x {extra_len}: {r}");
    assert_eq!(r["services_ready"], true, "{r}");
    assert_eq!(r["all_received"], true, "large reply lost: {r}");
    assert_eq!(r["names"].as_u64(), Some(13 + extra_params as u64), "{r}");
    assert_eq!(r["all_values"], r["names"], "{r}");
    let bytes = r["reply_bytes"].as_u64().unwrap();
    assert!(bytes >= min_bytes, "reply only {bytes} bytes: {r}");
    assert_eq!(
        r["after_received"], true,
        "reply after the large one lost: {r}"
    );
}

#[test]
fn get_parameters_reply_below_one_datagram_reaches_rclpy() {
    // 13 + 1 parameters, about 1.1 kB: one DATA submessage.
    check(42, 1, 32, 1_000);
}

#[test]
fn get_parameters_reply_of_4_kb_reaches_rclpy() {
    // 24 parameters like an arm node: 12 of the demo + 12 double arrays of 32.
    check(40, 12, 32, 3_000);
}

#[test]
fn get_parameters_reply_of_60_kb_reaches_rclpy() {
    // Far larger than a 1500-byte datagram, near the 64 KiB of one UDP datagram.
    check(41, 60, 120, 55_000);
}

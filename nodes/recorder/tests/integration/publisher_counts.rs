//! The recorder over DDS with the publishers' own counts (`publisher_counts`, [`coop_runtime::published`]):
//! a recorder frozen (SIGSTOP) while a best-effort publisher goes on, then stopped as soon as it thaws, has
//! not taken the last samples, so its sequence numbers cannot count them; the publishers' count does, and
//! tells apart the messages published before any reader existed (never sent). ROS domain 209.

use crate::common;

use std::time::Duration;

use common::*;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::rosgraph_msgs::Clock;
use coop_runtime::published::write_report;
use coop_runtime::qos;
use serde_json::Value;

fn clock(k: u32) -> Clock {
    Clock {
        clock: Time {
            sec: 0,
            nanosec: k * 1_000_000,
        },
    }
}

/// Records /clock: `early` messages published before the recorder exists, `before` once its reader
/// matched, `frozen` more while the recorder is stopped, then thaws and stops it at once; the summary's
/// entry of /clock.
fn record(domain: u16, name: &str, early: u32, before: u32, frozen: u32, counts: bool) -> Value {
    let c = loopback_container(domain);
    let node = c.node("clock_pub").build().unwrap();
    let p = node.publisher::<Clock>("/clock", qos::clock()).unwrap();
    for k in 0..early {
        p.publish(clock(k)).unwrap(); // no reader outside the container: in memory only
    }
    let bag = bag_path(name);
    let reports = bag.with_extension("published");
    let out = format!("output:={}", bag.display());
    let summary_file = bag.with_extension("summary.json");
    let summary_arg = format!("summary_file:={}", summary_file.display());
    let counts_arg = format!("publisher_counts:={}", reports.display());
    let mut args = vec!["--ros-args", "-p", &out, "-p", &summary_arg];
    args.extend(["-p", "topics:=[/clock]"]);
    if counts {
        args.extend(["-p", counts_arg.as_str()]);
    }
    let mut rec = recorder(domain, &args);
    assert!(
        rec.wait_for_log("subscribed to /clock", Duration::from_secs(30)),
        "{}",
        rec.log()
    );
    // the publisher learns of the reader (SEDP, then the container's 100 ms poll) before it goes on
    let t0 = std::time::Instant::now();
    while !p.has_remote_subscribers() {
        assert!(t0.elapsed() < Duration::from_secs(20), "no remote reader");
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(500));
    for k in 0..before {
        p.publish(clock(k)).unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(300));
    rec.signal("-STOP");
    for k in before..before + frozen {
        p.publish(clock(k)).unwrap();
        std::thread::sleep(Duration::from_micros(200));
    }
    // what the team's launcher does: the writers' counts are written as they close, the recorder
    // stopped after them
    write_report(&reports, std::process::id(), &c.published_counts()).unwrap();
    rec.signal("-CONT");
    rec.signal("-TERM");
    let code = rec.wait_exit(Duration::from_secs(20));
    let log = rec.log();
    assert_eq!(code.and_then(|s| s.code()), Some(0), "exit: {log}");
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary_file).unwrap()).unwrap();
    s["topics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["topic"] == "/clock")
        .cloned()
        .unwrap_or_else(|| panic!("/clock not recorded: {s}\n{log}"))
}

#[test]
fn the_publishers_count_the_samples_a_stopped_recorder_never_took() {
    let (early, before, frozen) = (40, 100, 2000);
    let sent = u64::from(before + frozen);
    let t = record(209, "coop_publisher_counts", early, before, frozen, true);
    assert_eq!(t["published_by"], "publishers", "{t}");
    assert_eq!(t["published"], sent + u64::from(early), "{t}");
    assert_eq!(t["never_sent"], early, "{t}");
    let in_bag = t["in_bag"].as_u64().unwrap();
    assert!(in_bag <= sent, "{t}");
    assert_eq!(t["missing"].as_u64().unwrap(), sent - in_bag, "{t}");

    // without the counts: the newest sequence number taken, at most what was written to DDS
    let n = sent;
    let t = record(
        209,
        "coop_publisher_counts_sn",
        early,
        before,
        frozen,
        false,
    );
    assert_eq!(t["published_by"], "sequence numbers", "{t}");
    assert!(t["published"].as_u64().unwrap() <= n, "{t}");
    eprintln!(
        "sequence numbers: {} of {n} written seen, {} in the bag",
        t["published"], t["in_bag"]
    );
}

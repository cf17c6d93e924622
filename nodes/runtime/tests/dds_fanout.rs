//! One DDS reader per (container, topic): every volatile subscription of a topic in a container is fed
//! by the one reader of the strongest QoS (reliable, then deepest), each sample taken and deserialized
//! once and copied to the others; each subscription keeps its own queue depth. A dropped subscription
//! does not end the reading for the others (the next strongest reader takes over, without handing out
//! a sample twice), and a topic whose subscriptions all went can be subscribed again.
//! Two containers of this process over loopback, ROS_DOMAIN_ID 23 (fixed, this file only; the two tests
//! use topics of their own).

#[path = "integration/common/mod.rs"]
mod common;

use std::time::{Duration, Instant};

use common::stamp;
use coop_msgs::std_msgs::Header;
use coop_runtime::qos::{self, History};
use coop_runtime::{Container, Publisher, Subscription};

const DOMAIN: u16 = 23;

fn container() -> Container {
    coop_test_support::runtime::loopback_container(DOMAIN)
}

fn deep() -> qos::QosProfile {
    qos::reliable_state().history(History::KeepLast { depth: 4000 })
}

/// Publishes negative stamps until every subscription got one (discovery on a loaded machine: up
/// to 120 s), then waits until nothing more comes and empties the queues.
fn match_all(p: &Publisher<Header>, subs: &[&Subscription<Header>]) {
    let t0 = Instant::now();
    let mut seen = vec![false; subs.len()];
    while !seen.iter().all(|s| *s) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "not matched within 120 s: {seen:?}"
        );
        p.publish(stamp(-1)).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        for (s, sub) in seen.iter_mut().zip(subs) {
            while sub.try_recv().is_some() {
                *s = true;
            }
        }
    }
    settle(subs);
}

/// Empties the queues until 300 ms pass with nothing new (late repairs of the matching phase).
fn settle(subs: &[&Subscription<Header>]) {
    let mut quiet = Instant::now();
    while quiet.elapsed() < Duration::from_millis(300) {
        std::thread::sleep(Duration::from_millis(20));
        for sub in subs {
            while sub.try_recv().is_some() {
                quiet = Instant::now();
            }
        }
    }
}

/// Publishes stamps `from..to` at about 1 kHz.
fn publish_range(p: &Publisher<Header>, from: i32, to: i32) {
    for k in from..to {
        p.publish(stamp(k)).unwrap();
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Receives until `n` non-negative stamps came (or 120 s passed); returns them.
fn receive(sub: &Subscription<Header>, n: usize) -> Vec<i32> {
    let mut got = vec![];
    let end = Instant::now() + Duration::from_secs(120);
    while got.len() < n && Instant::now() < end {
        if let Some(m) = sub.recv_timeout(Duration::from_millis(100)) {
            if m.stamp.sec >= 0 {
                got.push(m.stamp.sec);
            }
        }
    }
    got
}

#[test]
fn one_reader_feeds_every_subscription_of_the_topic_once_per_sample() {
    const N: i32 = 500;
    let topic = "/dds_fanout/a";
    let (ca, cb) = (container(), container());
    let src = ca.node("fan_src").build().unwrap();
    let p = src.publisher::<Header>(topic, deep()).unwrap();
    // Three nodes of one container: a best-effort depth-1 one first, then two reliable deep ones
    // (the shared reader becomes a reliable one's when they join).
    let (n1, n2, n3) = (
        cb.node("fan_one").build().unwrap(),
        cb.node("fan_two").build().unwrap(),
        cb.node("fan_three").build().unwrap(),
    );
    let s1 = n1
        .subscription::<Header>(
            topic,
            qos::sensor_data().history(History::KeepLast { depth: 1 }),
        )
        .unwrap();
    let s2 = n2.subscription::<Header>(topic, deep()).unwrap();
    let s3 = n3.subscription::<Header>(topic, deep()).unwrap();
    match_all(&p, &[&s1, &s2, &s3]);

    let taken0 = s2.dds_samples_taken();
    assert_eq!(taken0, s3.dds_samples_taken(), "one reader for both");
    assert_eq!(taken0, s1.dds_samples_taken(), "one reader for all three");
    publish_range(&p, 0, N);
    let want: Vec<i32> = (0..N).collect();
    assert_eq!(receive(&s2, N as usize), want, "reliable subscription 2");
    assert_eq!(receive(&s3, N as usize), want, "reliable subscription 3");
    // The depth-1 subscription keeps its own depth: it holds the newest sample only.
    let mut last = None;
    while let Some(m) = s1.try_recv() {
        assert!(last.is_none(), "a depth-1 queue held two samples");
        last = Some(m.stamp.sec);
    }
    assert_eq!(
        last,
        Some(N - 1),
        "the depth-1 subscription holds the newest sample"
    );
    assert!(
        s1.dropped() >= (N - 1) as u64,
        "keep-last 1 dropped the older ones"
    );
    assert_eq!(s2.dropped(), 0);
    // Each sample was taken from DDS once for the three subscriptions.
    assert_eq!(s2.dds_samples_taken() - taken0, N as u64);
}

#[test]
fn the_shared_reader_outlives_the_subscription_it_was_read_through() {
    const N: i32 = 200;
    let topic = "/dds_fanout/b";
    let (ca, cb) = (container(), container());
    let src = ca.node("handover_src").build().unwrap();
    let p = src.publisher::<Header>(topic, deep()).unwrap();
    let (n1, n2, n3) = (
        cb.node("handover_one").build().unwrap(),
        cb.node("handover_two").build().unwrap(),
        cb.node("handover_three").build().unwrap(),
    );
    // s1 is the strongest (deepest), so its reader is the one read.
    let s1 = n1
        .subscription::<Header>(
            topic,
            qos::reliable_state().history(History::KeepLast { depth: 8000 }),
        )
        .unwrap();
    let s2 = n2.subscription::<Header>(topic, deep()).unwrap();
    let s3 = n3
        .subscription::<Header>(
            topic,
            qos::sensor_data().history(History::KeepLast { depth: 4000 }),
        )
        .unwrap();
    match_all(&p, &[&s1, &s2, &s3]);
    publish_range(&p, 0, N);
    let want: Vec<i32> = (0..N).collect();
    assert_eq!(receive(&s1, N as usize), want);
    assert_eq!(receive(&s2, N as usize), want);
    settle(&[&s3]);

    // The subscription whose reader was read goes: s2's reader takes over and hands out only new
    // samples (its unread view of the first N is skipped by sequence number).
    drop(s1);
    publish_range(&p, N, 2 * N);
    let want2: Vec<i32> = (N..2 * N).collect();
    assert_eq!(
        receive(&s2, N as usize),
        want2,
        "after the read reader went"
    );
    let end = Instant::now() + Duration::from_millis(500);
    while let Some(m) = s2.recv_deadline(end) {
        assert!(m.stamp.sec < 0, "stamp {} handed out twice", m.stamp.sec);
    }
    settle(&[&s3]);

    // The last reliable one goes too: the best-effort one is read now.
    drop(s2);
    let t0 = Instant::now();
    let mut got = None;
    while got.is_none() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the best-effort subscription got nothing after the others went"
        );
        p.publish(stamp(3 * N)).unwrap();
        got = s3.recv_timeout(Duration::from_millis(50));
    }
    assert_eq!(got.unwrap().stamp.sec, 3 * N);

    // Every subscription of the topic went: a new one reads the topic again.
    drop(s3);
    let s4 = n3.subscription::<Header>(topic, deep()).unwrap();
    let t0 = Instant::now();
    loop {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "a new subscription after the last one went got nothing"
        );
        p.publish(stamp(4 * N)).unwrap();
        // (A reader new to the participant also gets what rustdds's topic cache still holds of
        // the topic: older stamps, skipped here.)
        if s4
            .recv_timeout(Duration::from_millis(50))
            .is_some_and(|m| m.stamp.sec == 4 * N)
        {
            break;
        }
    }
}

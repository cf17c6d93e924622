//! Link faults over real DDS between two containers of this process (loopback, own domains 84-88):
//! loss and delay at the configured rates, swaps seen by the subscriber and counted exactly, the same
//! fates with the same seed, in-memory delivery untouched, a malformed `COOP_LINK_FAULTS` refused.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coop_msgs::geometry_msgs::WrenchStamped;
use coop_runtime::link_faults::{LineReport, LinkFaultConfig};
use coop_runtime::qos::{self, History, QosProfile};
use coop_runtime::{Container, Publisher};
use coop_test_support::runtime::loopback;

fn container(domain: u16, faults: Option<&str>) -> Container {
    loopback(domain)
        .link_faults(faults.map(|f| LinkFaultConfig::parse(f).expect("valid rules")))
        .build()
}

fn deep() -> QosProfile {
    qos::reliable_state().history(History::KeepLast { depth: 4000 })
}

/// Index `i` in the stamp, so that the subscriber knows which message it got.
fn msg(i: u32) -> WrenchStamped {
    let mut m = WrenchStamped::default();
    m.header.stamp.sec = i as i32;
    m
}

/// Waits until the publisher sees a reader outside its container (discovery), then a little more for
/// the reliable match.
fn wait_matched<T: coop_runtime::Message>(p: &Publisher<T>) {
    let t0 = Instant::now();
    while !p.has_remote_subscribers() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "no remote reader on {} after 20 s",
            p.topic()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
}

type Arrivals = Arc<Mutex<Vec<(u32, Instant)>>>;

/// Collects (index, arrival time) of a subscription on a thread: waits up to 60 s for the first
/// message (discovery on a loaded machine), then until `quiet` passes without one.
fn collect(
    sub: coop_runtime::Subscription<WrenchStamped>,
    quiet: Duration,
) -> (Arrivals, std::thread::JoinHandle<()>) {
    let got: Arrivals = Arc::default();
    let g = Arc::clone(&got);
    let h = std::thread::spawn(move || {
        let mut wait = Duration::from_secs(60);
        while let Some(m) = sub.recv_timeout(wait) {
            g.lock()
                .unwrap()
                .push((m.header.stamp.sec as u32, Instant::now()));
            wait = quiet;
        }
    });
    (got, h)
}

/// Publishes 0..n at about `rate_hz`; returns the publish times.
fn publish_n(p: &Publisher<WrenchStamped>, n: u32, rate_hz: f64) -> Vec<Instant> {
    let t0 = Instant::now();
    let mut sent = Vec::with_capacity(n as usize);
    for i in 0..n {
        let due = t0 + Duration::from_secs_f64(i as f64 / rate_hz);
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
        sent.push(Instant::now());
        p.publish(msg(i)).unwrap();
    }
    sent
}

fn only_line(reports: &[LineReport], topic: &str) -> LineReport {
    let v: Vec<_> = reports.iter().filter(|r| r.topic == topic).collect();
    assert_eq!(
        v.len(),
        1,
        "one faulty subscription on {topic}: {reports:?}"
    );
    v[0].clone()
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

#[test]
fn loss_and_delay_at_the_configured_rates() {
    let domain = 93;
    // the publisher's container has faults too: they must not touch its in-memory subscriber
    let a = container(domain, Some("/lf/*:loss=0.5"));
    let b = container(domain, Some("/lf/a:loss=0.05,delay=5ms,jitter=1ms;seed=3"));
    let pa = a.node("pub").build().unwrap();
    let local = pa.subscription::<WrenchStamped>("/lf/a", deep()).unwrap();
    let p = pa.publisher::<WrenchStamped>("/lf/a", deep()).unwrap();
    let p_ctl = pa.publisher::<WrenchStamped>("/lf/ctl", deep()).unwrap();
    let nb = b.node("sub").build().unwrap();
    let (got, h) = collect(
        nb.subscription::<WrenchStamped>("/lf/a", deep()).unwrap(),
        Duration::from_secs(3),
    );
    let (got_ctl, h_ctl) = collect(
        nb.subscription::<WrenchStamped>("/lf/ctl", deep()).unwrap(),
        Duration::from_secs(3),
    );
    wait_matched(&p);
    wait_matched(&p_ctl);
    let n = 2000u32;
    let t0 = Instant::now();
    let mut sent = Vec::with_capacity(n as usize);
    for i in 0..n {
        let due = t0 + Duration::from_micros(1000 * i as u64);
        if let Some(w) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(w);
        }
        sent.push(Instant::now());
        p.publish(msg(i)).unwrap();
        p_ctl.publish(msg(i)).unwrap();
    }
    h.join().unwrap();
    h_ctl.join().unwrap();
    let got = got.lock().unwrap().clone();
    let ctl = got_ctl.lock().unwrap().clone();
    let r = only_line(&b.link_fault_reports(), "/lf/a");
    assert_eq!(r.node, "/sub");
    assert_eq!(r.pattern, "/lf/a");
    let c = r.counts;
    assert!(
        c.received >= (n as u64) * 98 / 100,
        "DDS delivered {} of {n}",
        c.received
    );
    // binomial(received, 0.05): 5 sigma
    let expect = 0.05 * c.received as f64;
    let sigma = (c.received as f64 * 0.05 * 0.95).sqrt();
    assert!(
        (c.dropped as f64 - expect).abs() < 5.0 * sigma,
        "dropped {} of {} (expected {expect:.0} +- {:.0})",
        c.dropped,
        c.received,
        5.0 * sigma
    );
    assert_eq!(got.len() as u64, c.delivered, "{r:?}");
    assert_eq!(c.delivered + c.dropped, c.received);
    assert_eq!(
        c.delayed,
        c.received - c.dropped,
        "every kept message delayed"
    );
    assert_eq!((c.reordered, r.pending), (0, 0));
    // jitter never reorders
    assert!(got.windows(2).all(|w| w[0].0 < w[1].0), "out of order");
    // every kept message at least 5 ms late; the median within the jitter (+ scheduling slack) of the
    // control topic's
    let lat: Vec<Duration> = got.iter().map(|(i, t)| *t - sent[*i as usize]).collect();
    let lat_ctl: Vec<Duration> = ctl.iter().map(|(i, t)| *t - sent[*i as usize]).collect();
    assert_eq!(ctl.len(), n as usize, "the control topic has no faults");
    let min = *lat.iter().min().unwrap();
    assert!(
        min >= Duration::from_millis(5),
        "a message came {min:?} after publish"
    );
    let (m, m_ctl) = (median(lat), median(lat_ctl));
    assert!(
        m >= m_ctl + Duration::from_millis(5) - Duration::from_micros(500)
            && m <= m_ctl + Duration::from_millis(6) + Duration::from_millis(10),
        "median latency {m:?} vs {m_ctl:?} without faults"
    );
    // in memory: everything, in order, and the publisher's own DDS samples never hit its fault line
    let mut local_idx = vec![];
    while let Some(msg) = local.try_recv() {
        local_idx.push(msg.header.stamp.sec as u32);
    }
    assert_eq!(local_idx, (0..n).collect::<Vec<_>>());
    let ra = only_line(&a.link_fault_reports(), "/lf/a");
    assert_eq!(ra.counts.received, 0, "{ra:?}");
    eprintln!(
        "loss/delay: {} (median latency {m:?}, control {m_ctl:?})",
        coop_runtime::link_faults::summary_line(&r)
    );
    a.close(Duration::ZERO);
    b.close(Duration::ZERO);
}

#[test]
fn swaps_are_seen_by_the_subscriber_and_counted_exactly() {
    let domain = 94;
    let a = container(domain, None);
    let b = container(domain, Some("/lf/r:reorder=0.1;seed=11"));
    let p = a
        .node("pub")
        .build()
        .unwrap()
        .publisher::<WrenchStamped>("/lf/r", deep())
        .unwrap();
    let nb = b.node("sub").build().unwrap();
    let (got, h) = collect(
        nb.subscription::<WrenchStamped>("/lf/r", deep()).unwrap(),
        Duration::from_secs(3),
    );
    wait_matched(&p);
    let n = 1000;
    publish_n(&p, n, 1000.0);
    h.join().unwrap();
    let got: Vec<u32> = got.lock().unwrap().iter().map(|x| x.0).collect();
    let c = only_line(&b.link_fault_reports(), "/lf/r").counts;
    assert_eq!(c.received, got.len() as u64, "no loss configured");
    let mut sorted = got.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), got.len(), "each message exactly once");
    let inversions = got.windows(2).filter(|w| w[0] > w[1]).count() as u64;
    assert_eq!(inversions, c.reordered - c.reorder_timeouts, "{c:?}");
    assert!(c.reordered > 0);
    // p = 0.1, but the message after a held one is never held itself: 0.1 / 1.1 of all
    let f = c.reordered as f64 / c.received as f64;
    assert!((f - 0.1 / 1.1).abs() < 0.04, "reordered fraction {f}");
    a.close(Duration::ZERO);
    b.close(Duration::ZERO);
}

#[test]
fn the_same_seed_drops_the_same_messages() {
    let domain = 95;
    let a = container(domain, None);
    let rules = |seed: u32| format!("/lf/s:loss=0.2;seed={seed}");
    let (r1, r2, r3) = (rules(5), rules(5), rules(6));
    let subs: Vec<Container> = [&r1, &r2, &r3]
        .iter()
        .map(|r| container(domain, Some(r)))
        .collect();
    let p = a
        .node("pub")
        .build()
        .unwrap()
        .publisher::<WrenchStamped>("/lf/s", deep())
        .unwrap();
    let mut cols = vec![];
    for c in &subs {
        // the same node name in each container: the same stream for the same seed
        let nb = c.node("sub").build().unwrap();
        cols.push(collect(
            nb.subscription::<WrenchStamped>("/lf/s", deep()).unwrap(),
            Duration::from_secs(3),
        ));
    }
    wait_matched(&p);
    std::thread::sleep(Duration::from_millis(1500)); // the other readers
    let n = 500u32;
    publish_n(&p, n, 500.0);
    // The fate of the j-th message a reader takes from DDS is fixed by the seed. A reader matched
    // late misses the first messages (reliable delivers the rest in order): compare fates by that
    // ordinal, over the messages every reader received.
    let mut fates = vec![];
    for ((got, h), c) in cols.into_iter().zip(&subs) {
        h.join().unwrap();
        let delivered: std::collections::HashSet<u32> =
            got.lock().unwrap().iter().map(|x| x.0).collect();
        let r = only_line(&c.link_fault_reports(), "/lf/s");
        assert_eq!(r.counts.delivered, delivered.len() as u64);
        let received = r.counts.received as u32;
        assert!(received >= n / 2, "a reader matched too late: {r:?}");
        let first = n - received;
        assert!(delivered.iter().all(|i| *i >= first), "{r:?}");
        fates.push(
            (0..received)
                .map(|j| delivered.contains(&(first + j)))
                .collect::<Vec<bool>>(),
        );
    }
    let common = fates.iter().map(Vec::len).min().unwrap();
    assert_eq!(
        fates[0][..common],
        fates[1][..common],
        "same seed, same fates"
    );
    assert_ne!(
        fates[0][..common],
        fates[2][..common],
        "another seed, other fates"
    );
    for c in subs.iter().chain([&a]) {
        c.close(Duration::ZERO);
    }
}

#[test]
fn a_malformed_environment_value_is_refused_naming_the_entry() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_coop_demo_node"))
        .env("ROS_DOMAIN_ID", "87")
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env(
            "COOP_LINK_FAULTS",
            "/object/*:loss=0.05;/arm1/wrench:drop=0.1",
        )
        .output()
        .expect("run coop_demo_node");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("COOP_LINK_FAULTS")
            && err.contains("/arm1/wrench:drop=0.1")
            && err.contains("unknown key 'drop'"),
        "{err}"
    );
}

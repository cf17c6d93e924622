//! Loaned messages (`coop_runtime::loan`): steady-state publish -> receive -> recycle cycles
//! inside one container allocate nothing (counted on the publishing and receiving thread by
//! coop_test_support's counting allocator), for 1 and for 3 local subscribers, for a
//! JointState (7 names, 7 positions) and a JointTrajectory, on one thread and with the
//! publisher in a Batch and each subscriber on its own thread; the runtime recycles evicted and
//! skipped messages itself; a subscriber in another container still gets the same messages
//! over DDS. Fixed ROS domains 41 (in-memory tests: no peer on their topics) and 42 (the DDS
//! test's two containers).

use std::time::{Duration, Instant};

use coop_msgs::builtin_interfaces::{Duration as RosDuration, Time};
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::trajectory_msgs::JointTrajectory;
use coop_runtime::qos;
use coop_runtime::{Container, Publisher, Subscription};
use coop_test_support::alloc::{allocations, assert_counts};
use coop_test_support::runtime::loopback_container;

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;

const WARM_UP: usize = 50;
const CYCLES: usize = 1000;
const DOMAIN_LOCAL: u16 = 41;
const DOMAIN_DDS: u16 = 42;

/// The joint names a node keeps (its model's order).
struct Joints {
    names: Vec<String>,
}

impl Joints {
    fn new() -> Self {
        Joints {
            names: (1..=7).map(|i| format!("right_lwr_a{i}_joint")).collect(),
        }
    }

    /// Overwrites every field of a (loaned, stale) joint state with step `k`'s values.
    fn fill_js(&self, m: &mut JointState, k: usize) {
        m.header.stamp = stamp(k);
        m.header.frame_id.clear();
        m.header.frame_id.push_str("robot2/base_link");
        m.name.clone_from(&self.names);
        m.position.clear();
        m.position.extend((0..7).map(|j| q(k, j)));
        m.velocity.clear();
        m.velocity.extend((0..7).map(|j| -q(k, j)));
        m.effort.clear();
    }

    fn check_js(&self, m: &JointState, k: usize) {
        assert_eq!(m.header.stamp, stamp(k));
        assert_eq!(m.header.frame_id, "robot2/base_link");
        assert_eq!(m.name, self.names);
        assert_eq!(m.position.len(), 7);
        assert_eq!(m.velocity.len(), 7);
        for j in 0..7 {
            assert_eq!(m.position[j], q(k, j));
            assert_eq!(m.velocity[j], -q(k, j));
        }
        assert!(m.effort.is_empty());
    }

    /// A one-point trajectory as the arm node sends it (positions, velocities, time 1 ms).
    fn fill_traj(&self, m: &mut JointTrajectory, k: usize) {
        m.header.stamp = stamp(k);
        m.header.frame_id.clear();
        m.joint_names.clone_from(&self.names);
        m.points.truncate(1);
        if m.points.is_empty() {
            m.points.push(Default::default());
        }
        let p = &mut m.points[0];
        p.positions.clear();
        p.positions.extend((0..7).map(|j| q(k, j)));
        p.velocities.clear();
        p.velocities.extend((0..7).map(|j| 2.0 * q(k, j)));
        p.accelerations.clear();
        p.effort.clear();
        p.time_from_start = RosDuration {
            sec: 0,
            nanosec: 1_000_000,
        };
    }

    fn check_traj(&self, m: &JointTrajectory, k: usize) {
        assert_eq!(m.header.stamp, stamp(k));
        assert_eq!(m.joint_names, self.names);
        assert_eq!(m.points.len(), 1);
        let p = &m.points[0];
        assert_eq!(p.positions.len(), 7);
        assert_eq!(p.velocities.len(), 7);
        for j in 0..7 {
            assert_eq!(p.positions[j], q(k, j));
            assert_eq!(p.velocities[j], 2.0 * q(k, j));
        }
        assert!(p.accelerations.is_empty() && p.effort.is_empty());
        assert_eq!(p.time_from_start.nanosec, 1_000_000);
    }
}

fn q(k: usize, j: usize) -> f64 {
    0.001 * k as f64 + 0.1 * j as f64
}

fn stamp(k: usize) -> Time {
    Time {
        sec: (k / 1000) as i32,
        nanosec: (k % 1000) as u32 * 1_000_000,
    }
}

/// One publisher node and `n` subscriber nodes on `topic` in one container.
fn graph<T: coop_runtime::Message>(
    c: &Container,
    topic: &str,
    n: usize,
) -> (Publisher<T>, Vec<Subscription<T>>) {
    let p = c.node(&format!("talker_{n}")).build().unwrap();
    let subs = (0..n)
        .map(|i| {
            c.node(&format!("listener_{n}_{i}"))
                .build()
                .unwrap()
                .subscription::<T>(topic, qos::sensor_data())
                .unwrap()
        })
        .collect();
    let publ = p.publisher::<T>(topic, qos::sensor_data()).unwrap();
    assert_eq!(publ.local_subscription_count(), n);
    (publ, subs)
}

/// Step `k` of a loop: loan, fill, publish; every subscriber receives, checks, recycles.
fn cycle<T: coop_runtime::Message + Default>(
    publ: &Publisher<T>,
    subs: &[Subscription<T>],
    k: usize,
    fill: &impl Fn(&mut T, usize),
    check: &impl Fn(&T, usize),
) {
    let mut m = publ.loan();
    fill(&mut m, k);
    publ.publish(m).unwrap();
    for s in subs {
        let got = s.try_recv().expect("delivered inside publish()");
        check(&got, k);
        s.recycle(got);
    }
}

/// Allocations of the measured cycles after a warm-up.
fn count_cycles<T: coop_runtime::Message + Default>(
    publ: &Publisher<T>,
    subs: &[Subscription<T>],
    fill: impl Fn(&mut T, usize),
    check: impl Fn(&T, usize),
) -> u64 {
    for k in 0..WARM_UP {
        cycle(publ, subs, k, &fill, &check);
    }
    let (n, ()) = allocations(|| {
        for k in WARM_UP..WARM_UP + CYCLES {
            cycle(publ, subs, k, &fill, &check);
        }
    });
    n
}

#[test]
fn the_counting_allocator_counts() {
    assert_counts();
}

#[test]
fn joint_state_cycles_allocate_nothing_with_1_and_3_subscribers() {
    let c = loopback_container(DOMAIN_LOCAL);
    let j = Joints::new();
    for n in [1, 3] {
        let topic = format!("/loan_test/js{n}");
        let (publ, subs) = graph::<JointState>(&c, &topic, n);
        let allocs = count_cycles(
            &publ,
            &subs,
            |m, k| j.fill_js(m, k),
            |m, k| j.check_js(m, k),
        );
        assert_eq!(
            allocs, 0,
            "{CYCLES} JointState cycles with {n} subscriber(s)"
        );
        let (len, cap) = publ.pool_status();
        assert_eq!(cap, 10 * n, "2 x {n} subscription(s) x depth 5");
        assert_eq!(len, n, "the {n} recycled messages wait in the pool");
    }
}

#[test]
fn joint_trajectory_cycles_allocate_nothing_with_1_and_3_subscribers() {
    let c = loopback_container(DOMAIN_LOCAL);
    let j = Joints::new();
    for n in [1, 3] {
        let topic = format!("/loan_test/traj{n}");
        let (publ, subs) = graph::<JointTrajectory>(&c, &topic, n);
        let allocs = count_cycles(
            &publ,
            &subs,
            |m, k| j.fill_traj(m, k),
            |m, k| j.check_traj(m, k),
        );
        assert_eq!(
            allocs, 0,
            "{CYCLES} JointTrajectory cycles with {n} subscriber(s)"
        );
    }
}

#[test]
fn publish_from_a_kept_message_allocates_nothing() {
    let c = loopback_container(DOMAIN_LOCAL);
    let j = Joints::new();
    let (publ, subs) = graph::<JointTrajectory>(&c, "/loan_test/kept", 3);
    // The node's own output message, updated in place each step.
    let mut out = JointTrajectory::default();
    let mut step = |k: usize| {
        j.fill_traj(&mut out, k);
        publ.publish_from(&out).unwrap();
        for s in &subs {
            let got = s.try_recv().unwrap();
            j.check_traj(&got, k);
            s.recycle(got);
        }
    };
    for k in 0..WARM_UP {
        step(k);
    }
    let (n, ()) = allocations(|| (WARM_UP..WARM_UP + CYCLES).for_each(&mut step));
    assert_eq!(n, 0);
}

/// crossbeam-channel allocates once per thread (its wait context) and once per channel (its
/// waiter list) on the first receive that really blocks: a warm-up whose messages were always
/// there already would leave that to the measured steps. So each receiving thread first waits
/// on its (still empty) channel until a wait allocated, which proves it blocked (a short
/// timeout can expire inside crossbeam's spinning before it blocks, on a loaded machine).
fn prime_blocking_receive<T>(rx: &crossbeam_channel::Receiver<T>) {
    for _ in 0..1000 {
        let (n, r) = allocations(|| rx.recv_timeout(Duration::from_millis(5)));
        assert!(r.is_err(), "the channel is empty while it is primed");
        if n > 0 {
            return;
        }
    }
    panic!("1000 receives with a 5 ms timeout on an empty channel never blocked");
}

#[test]
fn batched_cycles_across_threads_allocate_nothing() {
    // As in the suite: the publisher (the sim) publishes a step's messages inside a Batch on
    // its thread, each subscriber node runs on its own thread and recycles. Counted on every
    // thread; each step waits for the subscribers' acknowledgements (no fixed sleeps).
    let c = loopback_container(DOMAIN_LOCAL);
    let j = std::sync::Arc::new(Joints::new());
    let (publ, subs) = graph::<JointState>(&c, "/loan_test/threads", 3);
    let (ack_tx, ack_rx) = crossbeam_channel::bounded::<usize>(16);
    prime_blocking_receive(&ack_rx);
    let steps = WARM_UP + CYCLES;
    let workers: Vec<_> = subs
        .into_iter()
        .map(|s| {
            let j = std::sync::Arc::clone(&j);
            let ack = ack_tx.clone();
            std::thread::spawn(move || {
                prime_blocking_receive(s.receiver());
                ack.send(usize::MAX).unwrap(); // ready
                let run = |range: std::ops::Range<usize>| {
                    let mut per_step = vec![];
                    for k in range {
                        let (n, ()) = allocations(|| {
                            let m = s
                                .recv_timeout(Duration::from_secs(60))
                                .expect("the step's message arrives");
                            j.check_js(&m, k);
                            s.recycle(m);
                            ack.send(k).unwrap();
                        });
                        if n > 0 {
                            per_step.push((k, n));
                        }
                    }
                    per_step
                };
                run(0..WARM_UP);
                run(WARM_UP..steps)
            })
        })
        .collect();
    for _ in 0..3 {
        let ready = ack_rx.recv_timeout(Duration::from_secs(60));
        assert_eq!(ready, Ok(usize::MAX), "every subscriber thread starts");
    }
    let mut per_step = vec![];
    let mut step = |k: usize| {
        let (n, ()) = allocations(|| {
            {
                let _batch = coop_runtime::Batch::begin();
                let mut m = publ.loan();
                j.fill_js(&mut m, k);
                publ.publish(m).unwrap();
            }
            for _ in 0..3 {
                let got = ack_rx
                    .recv_timeout(Duration::from_secs(60))
                    .expect("every subscriber acknowledges");
                assert_eq!(got, k);
            }
        });
        if k >= WARM_UP && n > 0 {
            per_step.push((k, n));
        }
    };
    (0..steps).for_each(&mut step);
    let subscriber_allocs: Vec<_> = workers.into_iter().map(|w| w.join().unwrap()).collect();
    assert_eq!(per_step, [], "publishing thread: (step, allocations)");
    for s in &subscriber_allocs {
        assert_eq!(s, &[], "subscriber threads: (step, allocations)");
    }
}

#[test]
fn without_recycling_the_same_cycles_allocate() {
    // The counter sees this path: subscribers that drop their messages leave the pool empty,
    // so each loan is a default message that allocates while it is filled.
    let c = loopback_container(DOMAIN_LOCAL);
    let j = Joints::new();
    let (publ, subs) = graph::<JointState>(&c, "/loan_test/no_recycle", 3);
    let (n, ()) = allocations(|| {
        for k in 0..100 {
            let mut m = publ.loan();
            j.fill_js(&mut m, k);
            publ.publish(m).unwrap();
            for s in &subs {
                j.check_js(&s.try_recv().unwrap(), k);
            }
        }
    });
    // per step: 3 messages x (frame_id + names vec + 7 names + 2 vectors) at least
    assert!(n >= 100 * 3 * 11, "{n} allocations");
}

#[test]
fn evicted_and_skipped_messages_return_to_the_pool() {
    let c = loopback_container(DOMAIN_LOCAL);
    let j = Joints::new();
    let (publ, subs) = graph::<JointState>(&c, "/loan_test/evict", 1);
    let sub = &subs[0];
    assert_eq!(
        publ.pool_status(),
        (0, 10),
        "2 x depth 5 of one subscription"
    );
    // 8 publishes into a depth-5 queue: the 6th, 7th and 8th each evict the oldest into the
    // pool, and the 7th and 8th loan the one evicted just before.
    for k in 0..8 {
        let mut m = publ.loan();
        j.fill_js(&mut m, k);
        publ.publish(m).unwrap();
    }
    assert_eq!(sub.dropped(), 3);
    assert_eq!(publ.pool_status().0, 1);
    // latest(): the newest; the 4 older ones go to the pool.
    let newest = sub.latest().unwrap();
    j.check_js(&newest, 7);
    assert_eq!(publ.pool_status().0, 5);
    assert!(sub.recycle(newest));
    assert_eq!(publ.pool_status().0, 6);
    // The pool is bounded: beyond its capacity recycled messages are dropped.
    for _ in 0..4 {
        sub.recycle(JointState::default());
    }
    assert_eq!(publ.pool_status(), (10, 10));
    assert!(!sub.recycle(JointState::default()), "full: dropped");
    // A loan comes from the pool and carries an earlier message's contents.
    let stale = publ.loan();
    assert_eq!(stale.name, j.names, "a loan is stale until filled");
    assert_eq!(publ.pool_status().0, 9);
}

#[test]
fn the_pool_grows_with_the_subscriptions() {
    let c = loopback_container(DOMAIN_LOCAL);
    let n = c.node("n").build().unwrap();
    let publ = n
        .publisher::<JointState>("/loan_test/grow", qos::reliable_state())
        .unwrap();
    assert_eq!(publ.pool_status().1, 8, "no subscription: the minimum");
    let mut subs = vec![];
    for (i, want) in [(1, 20), (2, 40), (3, 60)] {
        subs.push(
            n.subscription::<JointState>("/loan_test/grow", qos::reliable_state())
                .unwrap(),
        );
        assert_eq!(subs.len(), i);
        assert_eq!(publ.pool_status().1, want, "2 x {i} x depth 10");
    }
}

#[test]
fn a_subscriber_in_another_container_gets_the_same_messages_over_dds() {
    let a = loopback_container(DOMAIN_DDS);
    let b = loopback_container(DOMAIN_DDS);
    let j = Joints::new();
    let talker = a.node("talker").build().unwrap();
    let local = a
        .node("local")
        .build()
        .unwrap()
        .subscription::<JointState>("/loan_test/dds", qos::reliable_state())
        .unwrap();
    let remote = b
        .node("remote")
        .build()
        .unwrap()
        .subscription::<JointState>("/loan_test/dds", qos::reliable_state())
        .unwrap();
    let publ = talker
        .publisher::<JointState>("/loan_test/dds", qos::reliable_state())
        .unwrap();
    // Wait for discovery (conditions, not sleeps): the remote reader is known, then a probe
    // gets through.
    let deadline = Instant::now() + Duration::from_secs(60);
    while !publ.has_remote_subscribers() {
        assert!(
            Instant::now() < deadline,
            "the other container's reader never matched"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let probe = |k: usize| {
        let mut m = publ.loan();
        j.fill_js(&mut m, k);
        publ.publish(m).unwrap();
        let got = local.try_recv().unwrap();
        j.check_js(&got, k);
        local.recycle(got);
    };
    let mut k = 0;
    let first = loop {
        probe(k);
        if let Some(m) = remote.recv_timeout(Duration::from_millis(200)) {
            break m;
        }
        assert!(Instant::now() < deadline, "no sample crossed DDS");
        k += 1;
    };
    let first_k = (first.position[0] * 1000.0).round() as usize;
    j.check_js(&first, first_k);
    // Now 50 loaned (stale, refilled) messages, one at a time (keep-last queues): the local
    // and the remote subscriber get each, with its new contents.
    let start = k + 1;
    for k in start..start + 50 {
        probe(k);
        loop {
            let m = remote
                .recv_deadline(deadline)
                .expect("every reliable sample arrives over DDS");
            let mk = (m.position[0] * 1000.0).round() as usize;
            if mk < k {
                continue; // an earlier probe, late
            }
            assert_eq!(mk, k);
            j.check_js(&m, k);
            remote.recycle(m); // from rustdds's deserializer into b's pool: fine
            break;
        }
    }
}

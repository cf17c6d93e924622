//! The executors (`coop_runtime::executor`): a node's turns on its own thread (`spin_alone`) and
//! many nodes on one thread (`Executor`): woken by messages and deadlines, ended by `Done`,
//! errors and the shutdown, no allocation per turn, and a two-node ping-pong in memory on one
//! thread. No timing asserts: every wait is for a condition, with generous deadlines.
//!
//! ROS domains 31-34 (one per test that builds a container).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::rosgraph_msgs::Clock as Tick;
use coop_runtime::executor::{spin_alone_on, Ended, Executor, Notify, Spin, Turn};
use coop_runtime::{qos, spin_alone, Container, NodeHandle, Publisher, Shutdown, Subscription};
use coop_test_support::alloc::{allocations, assert_counts};
use coop_test_support::runtime::loopback_container;

#[global_allocator]
static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;

fn tick(k: i32) -> Tick {
    Tick {
        clock: Time { sec: k, nanosec: 0 },
    }
}

/// Busy for `busy` turns, then idle until a deadline `gap` after the last busy turn, then
/// (once that deadline passed) done; records how late each post-deadline turn came.
struct Timer {
    busy: u32,
    gap: Duration,
    until: Option<Instant>,
    turns: u64,
    early_turns: u64,
}

impl Spin for Timer {
    type Error = String;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, String> {
        self.turns += 1;
        if self.busy > 0 {
            self.busy -= 1;
            return Ok(Turn::Busy);
        }
        match self.until {
            None => {
                let u = now + self.gap;
                self.until = Some(u);
                Ok(Turn::Idle { until: Some(u) })
            }
            Some(u) if now >= u => Ok(Turn::Done),
            Some(u) => {
                self.early_turns += 1;
                Ok(Turn::Idle { until: Some(u) })
            }
        }
    }
}

fn timer(busy: u32, gap_ms: u64) -> Timer {
    Timer {
        busy,
        gap: Duration::from_millis(gap_ms),
        until: None,
        turns: 0,
        early_turns: 0,
    }
}

#[test]
fn deadlines_wake_the_executor_and_done_ends_each_node() {
    let stop = Shutdown::new();
    let mut ex = Executor::new(Notify::new(), stop.clone());
    ex.add(timer(3, 30));
    ex.add(timer(0, 60));
    let mut ends = vec![];
    ex.spin(|i, r| ends.push((i, r)));
    ends.sort_by_key(|e| e.0); // (which deadline passes first depends on the load)
    assert_eq!(ends, vec![(0, Ok(Ended::Done)), (1, Ok(Ended::Done))]);
    let nodes = ex.into_nodes();
    // node 0: 3 busy turns, one that set the deadline, then only turns at or after it...
    // except those the other node's deadline caused (the executor turns every live node).
    assert!(nodes[0].turns >= 5, "{}", nodes[0].turns);
    assert!(nodes[1].turns >= 2);
    assert!(
        !stop.is_triggered(),
        "an executor ending does not trigger the shutdown"
    );
}

#[test]
fn spin_alone_sleeps_until_the_deadline() {
    let n = Notify::new();
    let stop = Shutdown::new();
    let mut t = timer(2, 40);
    let t0 = Instant::now();
    spin_alone_on(&mut t, &n, &stop).unwrap();
    assert!(t0.elapsed() >= Duration::from_millis(40));
    // nothing but the deadline woke it: at most a spurious turn or two before it
    assert!(
        t.early_turns <= 2,
        "{} turns before the deadline",
        t.early_turns
    );
    assert_eq!(t.turns, 2 + 1 + t.early_turns + 1);
}

/// Idle without a deadline until `stop` ... forever: only a message or the shutdown ends it.
struct Waiter {
    sub: Option<Subscription<Tick>>,
    got: Arc<AtomicU64>,
}

impl Spin for Waiter {
    type Error = String;
    fn spin_once(&mut self, _now: Instant) -> Result<Turn, String> {
        let mut busy = false;
        if let Some(s) = &self.sub {
            while let Some(m) = s.try_recv() {
                if m.clock.sec < 0 {
                    return Err(format!("negative tick {}", m.clock.sec));
                }
                self.got.fetch_add(1, Ordering::SeqCst);
                busy = true;
            }
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle { until: None }
        })
    }
}

#[test]
fn the_shutdown_wakes_a_sleeping_executor() {
    let stop = Shutdown::new();
    let notify = Notify::new();
    let got = Arc::new(AtomicU64::new(0));
    let (n2, s2, g2) = (Arc::clone(&notify), stop.clone(), Arc::clone(&got));
    let t = std::thread::spawn(move || {
        let mut ex = Executor::new(n2, s2);
        for _ in 0..3 {
            ex.add(Waiter {
                sub: None,
                got: Arc::clone(&g2),
            });
        }
        let mut ends = vec![];
        ex.spin(|i, r| ends.push((i, r)));
        (ends, ex.stats())
    });
    // Wait until it sleeps (a condition), then trigger.
    let deadline = Instant::now() + Duration::from_secs(60);
    while !notify.has_sleepers() {
        assert!(Instant::now() < deadline, "the executor never slept");
        std::thread::sleep(Duration::from_millis(1));
    }
    stop.trigger();
    let (ends, stats) = t.join().unwrap();
    assert_eq!(
        ends,
        (0..3).map(|i| (i, Ok(Ended::Shutdown))).collect::<Vec<_>>()
    );
    assert!(stats.sleeps >= 1 && stats.turns >= 3, "{stats:?}");
}

#[test]
fn a_message_wakes_spin_alone_and_an_error_ends_it() {
    let c = loopback_container(31);
    let rx_node = c.node("waiter").build().unwrap();
    let tx_node = c.node("sender").build().unwrap();
    let sub = rx_node
        .subscription::<Tick>("/exec_test/ticks", qos::reliable_state())
        .unwrap();
    let publ: Publisher<Tick> = tx_node
        .publisher("/exec_test/ticks", qos::reliable_state())
        .unwrap();
    let got = Arc::new(AtomicU64::new(0));
    let mut w = Waiter {
        sub: Some(sub),
        got: Arc::clone(&got),
    };
    let h = rx_node.clone();
    let t = std::thread::spawn(move || spin_alone(&mut w, &h));
    for k in 0..5 {
        // each message only after the previous one was handled (the loop slept in between)
        publ.publish(tick(k)).unwrap();
        let deadline = Instant::now() + Duration::from_secs(60);
        while got.load(Ordering::SeqCst) < (k + 1) as u64 {
            assert!(Instant::now() < deadline, "message {k} never handled");
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    publ.publish(tick(-1)).unwrap();
    assert_eq!(t.join().unwrap(), Err("negative tick -1".to_string()));
    c.shutdown().trigger();
    c.close(Duration::ZERO);
}

/// Node A sends tick k on /ping when it got pong k-1 (tick 0 first), node B answers each ping
/// with the same tick on /pong; A is done after `rounds` pongs.
struct Ping {
    publ: Publisher<Tick>,
    sub: Subscription<Tick>,
    next: i32,
    rounds: i32,
}

impl Spin for Ping {
    type Error = String;
    fn spin_once(&mut self, _now: Instant) -> Result<Turn, String> {
        if self.next == 0 {
            self.publ.publish(tick(0)).map_err(|e| e.to_string())?;
            self.next = 1;
            return Ok(Turn::Busy);
        }
        let mut busy = false;
        while let Some(m) = self.sub.try_recv() {
            if m.clock.sec != self.next - 1 {
                return Err(format!(
                    "pong {} while {} was due",
                    m.clock.sec,
                    self.next - 1
                ));
            }
            if self.next == self.rounds {
                return Ok(Turn::Done);
            }
            self.publ
                .publish(tick(self.next))
                .map_err(|e| e.to_string())?;
            self.next += 1;
            busy = true;
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle { until: None }
        })
    }
}

struct Pong {
    publ: Publisher<Tick>,
    sub: Subscription<Tick>,
    answered: u64,
}

impl Spin for Pong {
    type Error = String;
    fn spin_once(&mut self, _now: Instant) -> Result<Turn, String> {
        let mut busy = false;
        while let Some(m) = self.sub.try_recv() {
            self.publ.publish(m).map_err(|e| e.to_string())?;
            self.answered += 1;
            busy = true;
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle { until: None }
        })
    }
}

enum Either {
    Ping(Ping),
    Pong(Pong),
}

impl Spin for Either {
    type Error = String;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, String> {
        match self {
            Either::Ping(p) => p.spin_once(now),
            Either::Pong(p) => p.spin_once(now),
        }
    }
}

fn ping_pong(c: &Container, notify: &Arc<Notify>, rounds: i32) -> (NodeHandle, Either, Either) {
    let a = c
        .node("ping")
        .with_notify(Arc::clone(notify))
        .build()
        .unwrap();
    let b = c
        .node("pong")
        .with_notify(Arc::clone(notify))
        .build()
        .unwrap();
    assert!(Arc::ptr_eq(a.notify(), b.notify()));
    let rel = qos::reliable_state();
    let ping = Ping {
        publ: a.publisher("/exec_test/ping", rel.clone()).unwrap(),
        sub: a.subscription("/exec_test/pong", rel.clone()).unwrap(),
        next: 0,
        rounds,
    };
    let pong = Pong {
        publ: b.publisher("/exec_test/pong", rel.clone()).unwrap(),
        sub: b.subscription("/exec_test/ping", rel).unwrap(),
        answered: 0,
    };
    (a, Either::Ping(ping), Either::Pong(pong))
}

#[test]
fn two_nodes_ping_pong_on_one_thread() {
    let c = loopback_container(32);
    let notify = Notify::new();
    let (_a, ping, pong) = ping_pong(&c, &notify, 1000);
    let mut ex = Executor::new(Arc::clone(&notify), c.shutdown().clone());
    ex.add(ping);
    ex.add(pong);
    let stop = c.shutdown().clone();
    let mut ends = vec![];
    ex.spin(|i, r| {
        ends.push((i, r));
        stop.trigger(); // as the container: the first to end stops the others
    });
    assert_eq!(ends, vec![(0, Ok(Ended::Done)), (1, Ok(Ended::Shutdown))]);
    let stats = ex.stats();
    let nodes = ex.into_nodes();
    let Either::Pong(p) = &nodes[1] else {
        panic!("order kept")
    };
    assert_eq!(p.answered, 1000);
    // every message went from one turn to the next on this thread: it never had to sleep
    assert_eq!(stats.sleeps, 0, "{stats:?}");
    assert!(stats.rounds >= 1000, "{stats:?}");
    c.close(Duration::ZERO);
}

#[test]
fn turns_allocate_nothing() {
    assert_counts();
    // idle and busy turns and deadline sleeps of the executor
    let stop = Shutdown::new();
    let mut ex = Executor::new(Notify::new(), stop.clone());
    ex.add(timer(1000, 5));
    ex.add(timer(10, 20));
    let (n, ()) = allocations(|| ex.spin(|_, _| {}));
    assert_eq!(n, 0, "allocations in the executor's turns and sleeps");
    assert!(ex.stats().sleeps >= 1, "{:?}", ex.stats());
    // spin_alone
    let notify = Notify::new();
    let mut t = timer(100, 5);
    let (n, r) = allocations(|| spin_alone_on(&mut t, &notify, &stop));
    assert_eq!((n, r), (0, Ok(())));
    // an in-memory ping-pong after warm-up: push, notify, try_recv, no allocation
    let c = loopback_container(33);
    let shared = Notify::new();
    let (_a, ping, pong) = ping_pong(&c, &shared, 2000);
    let mut ex = Executor::new(Arc::clone(&shared), c.shutdown().clone());
    ex.add(ping);
    ex.add(pong);
    // warm-up: 1000 round trips
    let mut rounds_done = 0;
    while rounds_done < 1000 {
        for node in ex.nodes_mut() {
            node.spin_once(Instant::now()).unwrap();
        }
        let Either::Pong(p) = &ex.nodes_mut()[1] else {
            unreachable!()
        };
        rounds_done = p.answered;
    }
    // the next 900 round trips, turn by turn on this thread, counted
    let (n, ()) = allocations(|| {
        while rounds_done < 1900 {
            for node in ex.nodes_mut() {
                node.spin_once(Instant::now()).unwrap();
            }
            let Either::Pong(p) = &ex.nodes_mut()[1] else {
                unreachable!()
            };
            rounds_done = p.answered;
        }
    });
    assert_eq!(n, 0, "allocations in 900 in-memory round trips");
    c.close(Duration::ZERO);
}

#[test]
fn every_push_signals_the_nodes_notify_a_batch_when_it_ends() {
    let c = loopback_container(34);
    let shared = Notify::new();
    let a = c
        .node("a")
        .with_notify(Arc::clone(&shared))
        .build()
        .unwrap();
    let b = c.node("b").build().unwrap();
    assert!(!Arc::ptr_eq(a.notify(), b.notify()), "b has its own");
    let rel = qos::reliable_state();
    let sa: Subscription<Tick> = a.subscription("/exec_test/n", rel.clone()).unwrap();
    let publ: Publisher<Tick> = b.publisher("/exec_test/n", rel).unwrap();
    shared.clear();
    b.notify().clear();
    publ.publish(tick(1)).unwrap();
    assert!(shared.is_set(), "the subscriber's notify");
    assert!(!b.notify().is_set(), "not the publisher's");
    shared.clear();
    {
        let _batch = coop_runtime::Batch::begin();
        publ.publish(tick(2)).unwrap();
        assert!(!shared.is_set(), "held by the batch");
    }
    assert!(shared.is_set(), "signalled when the batch ends");
    assert_eq!(sa.try_recv().map(|m| m.clock.sec), Some(1));
    assert_eq!(sa.try_recv().map(|m| m.clock.sec), Some(2));
    // the shutdown wakes every node's notify
    shared.clear();
    b.notify().clear();
    c.shutdown().trigger();
    assert!(shared.is_set() && b.notify().is_set());
    c.close(Duration::ZERO);
}

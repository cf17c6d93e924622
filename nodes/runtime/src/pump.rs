//! The container's DDS pump: one thread polling every DDS reader of the container
//! (subscriptions and service servers) with mio and handing what arrives to in-memory
//! queues, so node loops block on channels; what one poll round takes is handed over in one
//! [`crate::Batch`], so a node woken by it finds all of its messages of that round at once.
//!
//! `COOP_DDS_STATS=1`: the pump counts, per topic, the DDS samples it took (from other
//! participants) and those of this container's own writers it skipped (they came in memory),
//! and prints the counts to stderr when it stops (`coop_runtime: DDS stats ...`), so the
//! samples that cross between containers per lockstep step can be read off a run.

use std::collections::HashMap;
use std::io;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use ros2_client::dds::rustdds::mio1::{self, event::Source, Events, Interest, Poll, Token, Waker};

/// Something the pump polls.
pub(crate) trait PumpItem: Send {
    /// The mio source to register (called by the default [`PumpItem::register`] only).
    fn source(&mut self) -> &mut dyn Source;
    /// Registers the item's mio source under `token` (readable). An item that swaps its
    /// source later (a shared DDS reader handing over to another) overrides this and keeps a
    /// clone of `registry`.
    fn register(&mut self, registry: &mio1::Registry, token: Token) -> io::Result<()> {
        registry.register(self.source(), token, Interest::READABLE)
    }
    /// Drains everything available (edge-triggered). Returns false when the item is dead
    /// and should be dropped.
    fn on_ready(&mut self) -> bool;
}

const WAKE: Token = Token(0);

/// Is `COOP_DDS_STATS=1` set (read once)?
pub(crate) fn stats_enabled() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var("COOP_DDS_STATS").is_ok_and(|v| v.trim() == "1"))
}

std::thread_local! {
    /// Per topic: (samples taken from other participants, own samples skipped, poll rounds
    /// that found the topic ready). Only the pump thread (and `Pump::add`) counts.
    static STATS: std::cell::RefCell<std::collections::BTreeMap<String, [u64; 3]>> =
        const { std::cell::RefCell::new(std::collections::BTreeMap::new()) };
}

/// Counts one sample of `topic` (slot 0: taken, 1: own skipped, 2: a ready round); a no-op
/// unless [`stats_enabled`].
pub(crate) fn count(topic: &str, slot: usize) {
    if !stats_enabled() {
        return;
    }
    STATS.with(|s| {
        let mut s = s.borrow_mut();
        match s.get_mut(topic) {
            Some(c) => c[slot] += 1,
            None => {
                let mut c = [0u64; 3];
                c[slot] = 1;
                s.insert(topic.to_string(), c);
            }
        }
    });
}

fn print_stats(rounds: u64) {
    if !stats_enabled() {
        return;
    }
    let pid = std::process::id();
    STATS.with(|s| {
        let s = s.borrow();
        let (mut taken, mut own) = (0, 0);
        for (t, c) in s.iter() {
            taken += c[0];
            own += c[1];
            eprintln!(
                "coop_runtime: DDS stats pid {pid}: {t}: taken {} own-skipped {} ready {}",
                c[0], c[1], c[2]
            );
        }
        eprintln!(
            "coop_runtime: DDS stats pid {pid}: total taken {taken} own-skipped {own} pump rounds {rounds}"
        );
    });
}

struct Shared {
    items: Mutex<HashMap<Token, Box<dyn PumpItem>>>,
    stop: AtomicBool,
}

pub(crate) struct Pump {
    shared: Arc<Shared>,
    registry: mio1::Registry,
    waker: Arc<Waker>,
    next: AtomicUsize,
    thread: Mutex<Option<JoinHandle<()>>>,
}

impl Pump {
    pub(crate) fn start() -> io::Result<Pump> {
        let mut poll = Poll::new()?;
        let registry = poll.registry().try_clone()?;
        let waker = Arc::new(Waker::new(poll.registry(), WAKE)?);
        let shared = Arc::new(Shared {
            items: Mutex::new(HashMap::new()),
            stop: AtomicBool::new(false),
        });
        let sh = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("coop_dds_pump".into())
            .spawn(move || {
                let mut events = Events::with_capacity(256);
                let mut rounds = 0u64;
                loop {
                    if let Err(e) = poll.poll(&mut events, Some(Duration::from_millis(500))) {
                        if e.kind() != io::ErrorKind::Interrupted {
                            eprintln!("coop_runtime: DDS pump poll error: {e}");
                        }
                        continue;
                    }
                    if sh.stop.load(Ordering::Acquire) {
                        print_stats(rounds);
                        break;
                    }
                    rounds += 1;
                    let mut items = sh.items.lock().unwrap();
                    // What one poll round takes from DDS reaches each node together (one
                    // wake-up of a node for, say, its joint state and wrench of a step).
                    let _batch = crate::pubsub::Batch::begin();
                    for ev in events.iter() {
                        let t = ev.token();
                        if t == WAKE {
                            continue;
                        }
                        let alive = match items.get_mut(&t) {
                            Some(it) => it.on_ready(),
                            None => true,
                        };
                        if !alive {
                            items.remove(&t);
                        }
                    }
                }
            })?;
        Ok(Pump {
            shared,
            registry,
            waker,
            next: AtomicUsize::new(1),
            thread: Mutex::new(Some(thread)),
        })
    }

    /// Registers an item; drains once in case data was already there.
    pub(crate) fn add(&self, item: Box<dyn PumpItem>) -> io::Result<()> {
        let tok = Token(self.next.fetch_add(1, Ordering::Relaxed));
        let mut items = self.shared.items.lock().unwrap();
        items.insert(tok, item);
        let it = items.get_mut(&tok).expect("just inserted");
        if let Err(e) = it.register(&self.registry, tok) {
            items.remove(&tok);
            return Err(e);
        }
        if !it.on_ready() {
            items.remove(&tok);
        }
        Ok(())
    }

    /// Stops the thread and drops every item (readers and servers).
    pub(crate) fn stop(&self) {
        self.shared.stop.store(true, Ordering::Release);
        let _ = self.waker.wake();
        if let Some(t) = self.thread.lock().unwrap().take() {
            let _ = t.join();
        }
        self.shared.items.lock().unwrap().clear();
    }
}

impl Drop for Pump {
    fn drop(&mut self) {
        self.stop();
    }
}

//! The container's DDS pump: one thread polling every DDS reader of the container
//! (subscriptions and service servers) with mio and handing what arrives to in-memory
//! queues, so node loops block on channels; what one poll round takes is handed over in one
//! [`crate::Batch`], so a node woken by it finds all of its messages of that round at once.

use std::collections::HashMap;
use std::io;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use ros2_client::dds::rustdds::mio1::{self, event::Source, Events, Interest, Poll, Token, Waker};

/// Something the pump polls.
pub(crate) trait PumpItem: Send {
    /// The mio source to register.
    fn source(&mut self) -> &mut dyn Source;
    /// Drains everything available (edge-triggered). Returns false when the item is dead
    /// and should be dropped.
    fn on_ready(&mut self) -> bool;
}

const WAKE: Token = Token(0);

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
                loop {
                    if let Err(e) = poll.poll(&mut events, Some(Duration::from_millis(500))) {
                        if e.kind() != io::ErrorKind::Interrupted {
                            eprintln!("coop_runtime: DDS pump poll error: {e}");
                        }
                        continue;
                    }
                    if sh.stop.load(Ordering::Acquire) {
                        break;
                    }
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
        self.registry
            .register(it.source(), tok, Interest::READABLE)?;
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

//! Nodes as sequences of non-blocking turns, and the executors that run them (rclcpp's
//! `spin_some` of one node, `spin` of a node alone, and the `SingleThreadedExecutor` a
//! component container runs all of its components on).
//!
//! - [`Spin`]: a node's turn handles what is queued and what is due, never blocks, and says
//!   what it did ([`Turn`]).
//! - [`Notify`]: the wake-up of a sleeping executor. Every push into a subscription of a node
//!   (in memory, from the DDS pump, a [`crate::Batch`] flush, a link-fault line) signals its
//!   node's `Notify`, and so does [`crate::Shutdown::trigger`]. Signalling costs one atomic store
//!   and load while nobody sleeps on it (no lock, no syscall).
//! - [`spin_alone`]: the thread-per-node loop over one node.
//! - [`Executor`]: many nodes on ONE thread, round-robin in the order they were added, until a
//!   full round finds every node idle; then it sleeps on the shared `Notify` until the earliest
//!   deadline. Messages between its nodes then cost a channel push and a `try_recv`: no thread
//!   wake-up at all. It allocates nothing per turn.
//!
//! ```no_run
//! use coop_runtime::executor::{spin_alone, Spin, Turn};
//! use std::time::Instant;
//! struct Echo { input: coop_runtime::Subscription<coop_msgs::std_msgs::String> }
//! impl Spin for Echo {
//!     type Error = coop_runtime::RuntimeError;
//!     fn spin_once(&mut self, _now: Instant) -> Result<Turn, Self::Error> {
//!         let mut busy = false;
//!         while let Some(_m) = self.input.try_recv() { busy = true; }
//!         Ok(if busy { Turn::Busy } else { Turn::Idle { until: None } })
//!     }
//! }
//! fn run(mut e: Echo, node: &coop_runtime::NodeHandle) -> Result<(), coop_runtime::RuntimeError> {
//!     spin_alone(&mut e, node)
//! }
//! ```

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

use crate::node::NodeHandle;
use crate::shutdown::Shutdown;

/// What a node's turn did (rclcpp: one spin_some of one node).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// It did work (handled a message, computed, published): poll every node again before sleeping.
    Busy,
    /// Nothing to do until a message reaches one of its subscriptions or `until` passes (None: messages only).
    Idle { until: Option<Instant> },
    /// Its loop has ended normally (duration reached, its own stop condition).
    Done,
}

/// A node as a sequence of non-blocking turns.
pub trait Spin {
    type Error;
    /// Handles what is queued and what is due at `now`; never blocks, never sleeps.
    fn spin_once(&mut self, now: Instant) -> Result<Turn, Self::Error>;
}

impl<S: Spin + ?Sized> Spin for Box<S> {
    type Error = S::Error;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, Self::Error> {
        (**self).spin_once(now)
    }
}

/// A wake-up flag one or more threads can sleep on (an auto-reset event). [`Notify::notify`]
/// sets it and wakes the sleepers; [`Notify::wait_until`] returns at once if it is set (and
/// clears it), else sleeps until it is set or the deadline passes. A notification given while
/// nobody sleeps is kept, so none is lost between a thread's last poll and its sleep:
/// [`Notify::clear`] before polling the inputs, then `wait_until`.
///
/// `notify` while nobody sleeps is an atomic store and an atomic load: no lock, no syscall.
pub struct Notify {
    set: AtomicBool,
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    cv: Condvar,
}

impl std::fmt::Debug for Notify {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Notify")
            .field("set", &self.set.load(Ordering::Relaxed))
            .field("sleepers", &self.sleepers.load(Ordering::Relaxed))
            .finish()
    }
}

impl Default for Notify {
    fn default() -> Self {
        Notify {
            set: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            cv: Condvar::new(),
        }
    }
}

impl Notify {
    pub fn new() -> Arc<Notify> {
        Arc::new(Notify::default())
    }

    /// Sets the flag and wakes every sleeper.
    #[inline]
    pub fn notify(&self) {
        self.set.store(true, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            // A sleeper counted itself while holding the lock and releases it only inside
            // `wait`: taking the lock here orders this notification after its sleep began.
            let _g = self.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.cv.notify_all();
        }
    }

    /// Clears the flag (call before polling the inputs it stands for).
    #[inline]
    pub fn clear(&self) {
        self.set.store(false, Ordering::SeqCst);
    }

    /// Is a thread sleeping in [`Notify::wait_until`]?
    pub fn has_sleepers(&self) -> bool {
        self.sleepers.load(Ordering::SeqCst) > 0
    }

    /// Is the flag set?
    pub fn is_set(&self) -> bool {
        self.set.load(Ordering::SeqCst)
    }

    /// Returns true (and clears the flag) once it is set, false when `deadline` passes first.
    /// `None`: no deadline.
    pub fn wait_until(&self, deadline: Option<Instant>) -> bool {
        if self.set.swap(false, Ordering::SeqCst) {
            return true;
        }
        let mut g = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        let woken = loop {
            if self.set.swap(false, Ordering::SeqCst) {
                break true;
            }
            match deadline {
                None => g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner()),
                Some(d) => {
                    let now = Instant::now();
                    if now >= d {
                        break false;
                    }
                    g = self
                        .cv
                        .wait_timeout(g, d - now)
                        .unwrap_or_else(|e| e.into_inner())
                        .0;
                }
            }
        };
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
        woken
    }
}

/// The thread-per-node loop: turns until the node is idle, then sleeps on its node's
/// [`Notify`] until a message arrives or its `until` passes; ends when the node is
/// [`Turn::Done`], on its first error, or once the shutdown is triggered.
pub fn spin_alone<S: Spin + ?Sized>(node: &mut S, handle: &NodeHandle) -> Result<(), S::Error> {
    spin_alone_on(node, handle.notify(), handle.shutdown())
}

/// [`spin_alone`] with an explicit wake-up and shutdown (the notify must be the one the
/// node's subscriptions signal).
pub fn spin_alone_on<S: Spin + ?Sized>(
    node: &mut S,
    notify: &Notify,
    shutdown: &Shutdown,
) -> Result<(), S::Error> {
    loop {
        notify.clear();
        if shutdown.is_triggered() {
            return Ok(());
        }
        match node.spin_once(Instant::now())? {
            Turn::Busy => {}
            Turn::Done => return Ok(()),
            Turn::Idle { until } => {
                notify.wait_until(until);
            }
        }
    }
}

/// How an executor's nodes ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// It returned [`Turn::Done`].
    Done,
    /// The shutdown was triggered while it was still running.
    Shutdown,
}

/// What an executor did (counts since it started).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExecutorStats {
    /// Rounds over the nodes.
    pub rounds: u64,
    /// Turns (`spin_once` calls).
    pub turns: u64,
    /// Times it slept on the notify (every node idle).
    pub sleeps: u64,
}

/// Many nodes on one thread (rclcpp's `SingleThreadedExecutor`): round-robin over the nodes
/// in the order they were added, one turn each, until a full round has every node idle;
/// then it sleeps on the shared [`Notify`] until a message arrives, the earliest `until`
/// passes or the shutdown is triggered. Deterministic order; no allocation per turn.
///
/// Every node it runs must signal its `notify` (build the nodes with
/// [`crate::NodeBuilder::with_notify`] and the same `Arc<Notify>`), else the executor sleeps
/// through their messages.
pub struct Executor<S: Spin> {
    nodes: Vec<S>,
    live: Vec<bool>,
    notify: Arc<Notify>,
    shutdown: Shutdown,
    stats: ExecutorStats,
}

impl<S: Spin> Executor<S> {
    /// An executor sleeping on `notify`; `shutdown` ends it (and wakes it: it is registered).
    pub fn new(notify: Arc<Notify>, shutdown: Shutdown) -> Self {
        shutdown.wake_on_trigger(&notify);
        Executor {
            nodes: vec![],
            live: vec![],
            notify,
            shutdown,
            stats: ExecutorStats::default(),
        }
    }

    /// Adds a node (turns come in the order of adding); returns its index.
    pub fn add(&mut self, node: S) -> usize {
        self.nodes.push(node);
        self.live.push(true);
        self.nodes.len() - 1
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn notify(&self) -> &Arc<Notify> {
        &self.notify
    }

    pub fn stats(&self) -> ExecutorStats {
        self.stats
    }

    /// The nodes, in the order they were added.
    pub fn nodes_mut(&mut self) -> &mut [S] {
        &mut self.nodes
    }

    /// Gives the nodes back (in the order they were added).
    pub fn into_nodes(self) -> Vec<S> {
        self.nodes
    }

    /// Runs until every node ended (done or failed) or the shutdown is triggered. `ended` is
    /// called once per node, when it ends: `Ok(Ended::Done)`, `Err(e)` on its first error (the
    /// node is not turned again), or `Ok(Ended::Shutdown)` for the nodes still running when the
    /// shutdown came. Whether one node's end stops the others is the caller's choice (trigger
    /// the shutdown from `ended`).
    pub fn spin(&mut self, mut ended: impl FnMut(usize, Result<Ended, S::Error>)) {
        let mut remaining = self.live.iter().filter(|l| **l).count();
        while remaining > 0 {
            self.notify.clear();
            if self.shutdown.is_triggered() {
                break;
            }
            self.stats.rounds += 1;
            let mut busy = false;
            let mut earliest: Option<Instant> = None;
            for i in 0..self.nodes.len() {
                if !self.live[i] {
                    continue;
                }
                self.stats.turns += 1;
                match self.nodes[i].spin_once(Instant::now()) {
                    Ok(Turn::Busy) => busy = true,
                    Ok(Turn::Idle { until }) => {
                        if let Some(u) = until {
                            earliest = Some(earliest.map_or(u, |e| e.min(u)));
                        }
                    }
                    Ok(Turn::Done) => {
                        self.live[i] = false;
                        remaining -= 1;
                        ended(i, Ok(Ended::Done));
                    }
                    Err(e) => {
                        self.live[i] = false;
                        remaining -= 1;
                        ended(i, Err(e));
                    }
                }
            }
            if !busy && remaining > 0 && !self.shutdown.is_triggered() {
                self.stats.sleeps += 1;
                self.notify.wait_until(earliest);
            }
        }
        for i in 0..self.nodes.len() {
            if self.live[i] {
                self.live[i] = false;
                ended(i, Ok(Ended::Shutdown));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_notification_before_the_wait_is_kept() {
        let n = Notify::new();
        n.notify();
        assert!(n.is_set());
        assert!(n.wait_until(Some(Instant::now() + Duration::from_secs(30))));
        assert!(!n.is_set(), "the wait consumed it");
        let t0 = Instant::now();
        assert!(!n.wait_until(Some(t0 + Duration::from_millis(20))));
        assert!(t0.elapsed() >= Duration::from_millis(20));
        n.notify();
        n.clear();
        assert!(!n.wait_until(Some(Instant::now())), "cleared");
    }

    #[test]
    fn notify_wakes_a_sleeper_without_deadline() {
        let n = Notify::new();
        let n2 = Arc::clone(&n);
        let t = std::thread::spawn(move || n2.wait_until(None));
        // wait until it sleeps (a condition, not a fixed sleep)
        while !n.has_sleepers() {
            std::thread::yield_now();
        }
        n.notify();
        assert!(t.join().unwrap());
    }
}

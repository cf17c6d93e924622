//! Clean exit on SIGINT/SIGTERM: a flag and a channel that disconnects when shutdown is
//! requested, so `select!` loops wake at once, and the [`Notify`]s of the executors and
//! `spin_alone` loops it is to wake.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender};

use crate::executor::Notify;

struct Inner {
    flag: AtomicBool,
    tx: Mutex<Option<Sender<()>>>,
    rx: Receiver<()>,
    /// Woken by [`Shutdown::trigger`] (each once, deduplicated by pointer).
    notifies: Mutex<Vec<Arc<Notify>>>,
}

/// Shared shutdown request.
#[derive(Clone)]
pub struct Shutdown {
    inner: Arc<Inner>,
}

impl Default for Shutdown {
    fn default() -> Self {
        Self::new()
    }
}

impl Shutdown {
    pub fn new() -> Shutdown {
        let (tx, rx) = crossbeam_channel::bounded(0);
        Shutdown {
            inner: Arc::new(Inner {
                flag: AtomicBool::new(false),
                tx: Mutex::new(Some(tx)),
                rx,
                notifies: Mutex::new(vec![]),
            }),
        }
    }

    /// Triggers on SIGINT and SIGTERM (a thread waits for them).
    pub fn install_signal_handlers(&self) -> std::io::Result<()> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
        let me = self.clone();
        std::thread::Builder::new()
            .name("coop_signals".into())
            .spawn(move || {
                if signals.forever().next().is_some() {
                    me.trigger();
                }
            })?;
        Ok(())
    }

    /// Requests shutdown (idempotent).
    pub fn trigger(&self) {
        self.inner.flag.store(true, Ordering::Release);
        self.inner.tx.lock().unwrap().take();
        // (no allocation: a node may trigger it from its 1 kHz turn)
        for n in self
            .inner
            .notifies
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
        {
            n.notify();
        }
    }

    /// Makes [`Shutdown::trigger`] wake `n` too (at once if already triggered).
    pub fn wake_on_trigger(&self, n: &Arc<Notify>) {
        {
            let mut l = self
                .inner
                .notifies
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            if !l.iter().any(|x| Arc::ptr_eq(x, n)) {
                l.push(Arc::clone(n));
            }
        }
        if self.is_triggered() {
            n.notify();
        }
    }

    pub fn is_triggered(&self) -> bool {
        self.inner.flag.load(Ordering::Acquire)
    }

    /// Disconnects (a `recv` returns `Err`) once shutdown is requested: use it in
    /// `select!` as `recv(shutdown.receiver()) -> _ => break`.
    pub fn receiver(&self) -> &Receiver<()> {
        &self.inner.rx
    }

    /// Waits up to `d`; true if shutdown was requested.
    pub fn wait_timeout(&self, d: Duration) -> bool {
        if self.is_triggered() {
            return true;
        }
        let _ = self.inner.rx.recv_timeout(d);
        self.is_triggered()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn trigger_wakes_waiters() {
        let s = Shutdown::new();
        assert!(!s.wait_timeout(Duration::from_millis(10)));
        let s2 = s.clone();
        let t = std::thread::spawn(move || {
            let t0 = Instant::now();
            let r = s2.receiver().recv_timeout(Duration::from_secs(5));
            (r.is_err(), t0.elapsed())
        });
        std::thread::sleep(Duration::from_millis(50));
        s.trigger();
        let (woke, dt) = t.join().unwrap();
        assert!(woke && dt < Duration::from_secs(4));
        assert!(s.is_triggered() && s.wait_timeout(Duration::from_secs(5)));
    }

    #[test]
    fn trigger_wakes_a_notify_sleeper() {
        let s = Shutdown::new();
        let n = Notify::new();
        s.wake_on_trigger(&n);
        s.wake_on_trigger(&n); // once only
        assert_eq!(s.inner.notifies.lock().unwrap().len(), 1);
        let n2 = Arc::clone(&n);
        let t = std::thread::spawn(move || n2.wait_until(None));
        s.trigger();
        assert!(t.join().unwrap(), "woken by the trigger");
        // registered after the trigger: notified at once
        let late = Notify::new();
        s.wake_on_trigger(&late);
        assert!(late.is_set());
    }
}

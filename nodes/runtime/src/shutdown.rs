//! Clean exit on SIGINT/SIGTERM: a flag and a channel that disconnects when shutdown is
//! requested, so `select!` loops wake at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender};

struct Inner {
    flag: AtomicBool,
    tx: Mutex<Option<Sender<()>>>,
    rx: Receiver<()>,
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
}

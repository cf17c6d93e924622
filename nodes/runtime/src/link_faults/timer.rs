//! The timer thread of a container's link faults: a deadline heap and a condition variable
//! (no polling); each due subscription's delay line releases what is due into its queue.
//! [`LinkFaults`] owns it, with the rules and the lines, and writes the report at the end.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::PathBuf;
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use super::config::LinkFaultConfig;
use super::line::{FaultLine, Line};
use super::report::{reports_json, summary_line, LineReport};
use super::ENV_REPORT;
use crate::pubsub::Sink;

const TIMER_CAPACITY: usize = 1024;

struct TimerState {
    heap: BinaryHeap<Reverse<(Instant, usize)>>,
    stop: bool,
}

/// The timer's side shared with the lines: the deadline heap (due time, line index) and the
/// lines.
pub(super) struct TimerShared {
    state: Mutex<TimerState>,
    cv: Condvar,
    lines: Mutex<Vec<Arc<dyn Line>>>,
}

impl TimerShared {
    /// Wakes the timer at `due` for line `line` (its index in `lines`).
    pub(super) fn schedule(&self, due: Instant, line: usize) {
        let mut st = self.state.lock().unwrap();
        let earliest = st.heap.peek().is_none_or(|Reverse((d, _))| due < *d);
        st.heap.push(Reverse((due, line)));
        drop(st);
        if earliest {
            self.cv.notify_one();
        }
    }
}

/// The link faults of one container: its rules, its timer thread and its lines.
pub(crate) struct LinkFaults {
    cfg: LinkFaultConfig,
    timer: Arc<TimerShared>,
    thread: Mutex<Option<JoinHandle<()>>>,
    finished: Mutex<bool>,
}

impl LinkFaults {
    /// Starts the timer thread (only when there are rules).
    pub(crate) fn start(cfg: LinkFaultConfig) -> std::io::Result<Option<LinkFaults>> {
        if cfg.rules.is_empty() {
            return Ok(None);
        }
        let timer = Arc::new(TimerShared {
            state: Mutex::new(TimerState {
                heap: BinaryHeap::with_capacity(TIMER_CAPACITY),
                stop: false,
            }),
            cv: Condvar::new(),
            lines: Mutex::new(vec![]),
        });
        let t = Arc::clone(&timer);
        let thread = std::thread::Builder::new()
            .name("coop_link_faults".into())
            .spawn(move || timer_loop(&t))?;
        Ok(Some(LinkFaults {
            cfg,
            timer,
            thread: Mutex::new(Some(thread)),
            finished: Mutex::new(false),
        }))
    }

    /// A fault line for a subscription of `node` on `topic`, if a rule matches.
    pub(crate) fn line_for<T: Send + 'static>(
        &self,
        topic: &str,
        node: &str,
        sink: &Sink<T>,
    ) -> Option<Arc<FaultLine<T>>> {
        let rule = self.cfg.rule_for(topic)?;
        let mut lines = self.timer.lines.lock().unwrap();
        let line = Arc::new(FaultLine::new(
            rule,
            self.cfg.seed,
            topic,
            node,
            sink,
            Arc::clone(&self.timer),
            lines.len(),
        ));
        lines.push(Arc::clone(&line) as Arc<dyn Line>);
        Some(line)
    }

    /// The counts so far, one entry per faulty subscription.
    pub(crate) fn reports(&self) -> Vec<LineReport> {
        let lines = self.timer.lines.lock().unwrap().clone();
        lines.iter().map(|l| l.report()).collect()
    }

    /// Stops the timer (what is still delayed is lost with the container) and prints the counts to
    /// stderr (and to `COOP_LINK_FAULTS_REPORT`); once.
    pub(crate) fn finish(&self) {
        let mut fin = self.finished.lock().unwrap();
        if *fin {
            return;
        }
        *fin = true;
        self.timer.state.lock().unwrap().stop = true;
        self.timer.cv.notify_one();
        if let Some(t) = self.thread.lock().unwrap().take() {
            let _ = t.join();
        }
        let reports = self.reports();
        for r in &reports {
            eprintln!("coop_runtime: link faults: {}", summary_line(r));
        }
        if let Some(dir) = std::env::var_os(ENV_REPORT) {
            let path = PathBuf::from(dir).join(format!("link_faults_{}.json", std::process::id()));
            if let Err(e) = std::fs::write(&path, reports_json(&self.cfg, &reports)) {
                eprintln!(
                    "coop_runtime: link faults: cannot write {}: {e}",
                    path.display()
                );
            }
        }
    }
}

impl Drop for LinkFaults {
    fn drop(&mut self) {
        self.finish();
    }
}

fn timer_loop(t: &TimerShared) {
    let mut due_lines: Vec<usize> = Vec::with_capacity(TIMER_CAPACITY);
    let mut st = t.state.lock().unwrap();
    loop {
        if st.stop {
            return;
        }
        let now = Instant::now();
        due_lines.clear();
        while let Some(Reverse((d, l))) = st.heap.peek().copied() {
            if d > now {
                break;
            }
            st.heap.pop();
            if !due_lines.contains(&l) {
                due_lines.push(l);
            }
        }
        if !due_lines.is_empty() {
            drop(st);
            let lines = t.lines.lock().unwrap();
            for &l in &due_lines {
                if let Some(line) = lines.get(l) {
                    line.release(now);
                }
            }
            drop(lines);
            st = t.state.lock().unwrap();
            continue;
        }
        st = match st.heap.peek() {
            Some(Reverse((d, _))) => {
                let wait = d.saturating_duration_since(now);
                t.cv.wait_timeout(st, wait).unwrap().0
            }
            None => t.cv.wait(st).unwrap(),
        };
    }
}

//! The echo side of `coop-bench hop`: the peer that answers. [`echo_main`] is the `coop-bench hop-echo`
//! process (republishes every ping on its pong topic, records the one-way latency of each ping, speaks a
//! line protocol on stdin/stdout); [`Echo`] is the pinger's handle on that child process (spawn, the
//! protocol's requests, shutdown).

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, Publisher, Subscription};
use serde_json::Value;

use super::measure::latency_stats;
use super::{container, mono_ns, rt_err, stamp_ns, HopConfig, Probe, PAYLOADS};
use crate::errors::BenchError;

/// The echo side (`coop-bench hop-echo --domain N`): republishes every ping on its pong topic; on stdin
/// `mark NAME` clears NAME's one-way record and answers `marked`; `report` prints one JSON line with the
/// one-way latency per payload since its mark; end of stdin ends it.
pub fn echo_main(domain: u16, fifo: bool) -> Result<(), BenchError> {
    let c = container(domain)?;
    let node = c.node("hop_echo").build().map_err(|e| rt_err("node", e))?;
    if fifo {
        let _ = coop_runtime::realtime::set_current_thread_fifo(80);
    }
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let records: Arc<Vec<Mutex<Vec<u64>>>> = Arc::new(
        PAYLOADS
            .iter()
            .map(|_| Mutex::new(Vec::with_capacity(1 << 16)))
            .collect(),
    );
    let marks = Arc::new(AtomicUsize::new(0));
    let mut handles = vec![];
    {
        let (p, s) = echo_pair::<JointState>(&node, PAYLOADS[0])?;
        let (st, rec) = (Arc::clone(&stop), Arc::clone(&records));
        handles.push(std::thread::spawn(move || {
            echo_loop(p, s, &st, &rec[0], fifo)
        }));
        let (p, s) = echo_pair::<Header>(&node, PAYLOADS[1])?;
        let (st, rec) = (Arc::clone(&stop), Arc::clone(&records));
        handles.push(std::thread::spawn(move || {
            echo_loop(p, s, &st, &rec[1], fifo)
        }));
    }
    let stdin = std::io::stdin();
    let mut out = std::io::stdout();
    println!("ready");
    let _ = out.flush();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        let mut w = line.split_whitespace();
        match (w.next(), w.next()) {
            (Some("mark"), Some(name)) => {
                if let Some(i) = PAYLOADS.iter().position(|p| p.0 == name) {
                    records[i].lock().unwrap().clear();
                }
                marks.fetch_add(1, Ordering::Relaxed);
                println!("marked");
            }
            (Some("report"), _) => {
                let mut r = serde_json::Map::new();
                for (i, p) in PAYLOADS.iter().enumerate() {
                    let mut v = records[i].lock().unwrap().clone();
                    r.insert(p.0.into(), latency_stats(&mut v));
                }
                println!("{}", Value::Object(r));
            }
            _ => {}
        }
        let _ = out.flush();
    }
    stop.store(true, Ordering::Release);
    for h in handles {
        let _ = h.join();
    }
    c.close(Duration::from_millis(50));
    Ok(())
}

fn echo_pair<T: Probe>(
    node: &coop_runtime::NodeHandle,
    p: (&str, &str, &str),
) -> Result<(Publisher<T>, Subscription<T>), BenchError> {
    let s = node
        .subscription::<T>(p.1, qos::reliable_state())
        .map_err(|e| rt_err("subscription", e))?;
    let pb = node
        .publisher::<T>(p.2, qos::reliable_state())
        .map_err(|e| rt_err("publisher", e))?;
    Ok((pb, s))
}

fn echo_loop<T: Probe>(
    pong: Publisher<T>,
    ping: Subscription<T>,
    stop: &std::sync::atomic::AtomicBool,
    rec: &Mutex<Vec<u64>>,
    fifo: bool,
) {
    if fifo {
        let _ = coop_runtime::realtime::set_current_thread_fifo(80);
    }
    while !stop.load(Ordering::Acquire) {
        if let Some(m) = ping.recv_timeout(Duration::from_millis(100)) {
            let one_way = mono_ns().saturating_sub(stamp_ns(m.stamp()));
            {
                let mut r = rec.lock().unwrap();
                if r.len() < r.capacity() {
                    r.push(one_way);
                }
            }
            if let Err(e) = pong.publish(m) {
                eprintln!("coop-bench hop-echo: {e}");
            }
        }
    }
}

pub(super) struct Echo {
    child: Child,
    out: BufReader<std::process::ChildStdout>,
}

impl Echo {
    pub(super) fn start(cfg: &HopConfig) -> Result<Echo, BenchError> {
        let exe = std::env::current_exe().map_err(|e| rt_err("current_exe", e))?;
        let mut cmd = Command::new(exe);
        cmd.args(["hop-echo", "--domain", &cfg.domain.to_string()]);
        if cfg.fifo {
            cmd.arg("--fifo");
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| rt_err("spawn hop-echo", e))?;
        let out = BufReader::new(child.stdout.take().expect("piped"));
        let mut e = Echo { child, out };
        let l = e.line()?;
        if l != "ready" {
            return Err(rt_err("hop-echo", format!("expected 'ready', got '{l}'")));
        }
        Ok(e)
    }

    fn line(&mut self) -> Result<String, BenchError> {
        let mut s = String::new();
        let n = self
            .out
            .read_line(&mut s)
            .map_err(|e| rt_err("hop-echo stdout", e))?;
        if n == 0 {
            return Err(rt_err("hop-echo", "exited"));
        }
        Ok(s.trim().to_string())
    }

    pub(super) fn send(&mut self, cmd: &str) -> Result<String, BenchError> {
        let stdin = self.child.stdin.as_mut().expect("piped");
        writeln!(stdin, "{cmd}").map_err(|e| rt_err("hop-echo stdin", e))?;
        stdin.flush().map_err(|e| rt_err("hop-echo stdin", e))?;
        self.line()
    }

    pub(super) fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Echo {
    fn drop(&mut self) {
        drop(self.child.stdin.take());
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

//! `coop-bench hop`: what one DDS hop between two containers of this host costs, with the suite's own
//! runtime (a [`coop_runtime::Publisher`] in one process, a [`coop_runtime::Subscription`] in another).
//!
//! The pinger (this process, one Container, node `hop_ping`) publishes a ping at a fixed rate (1 kHz by
//! default) whose `header.stamp` is the CLOCK_MONOTONIC time of the publish; the echo (a child process
//! `coop-bench hop-echo`, its own Container, node `hop_echo`) republishes every ping it receives unchanged
//! on the pong topic, and the pinger takes `now - stamp` of each pong: one round trip = two hops (ping and
//! pong). CLOCK_MONOTONIC is one clock for every process of the host, so the echo also measures the one-way
//! latency of the ping (publish in the pinger -> received by the echo's node thread).
//!
//! Two payloads, each on its own pair of topics, reliable keep-last 10 volatile (`qos::reliable_state`, as
//! the suite's state topics): a `sensor_msgs/JointState` of a 7-joint arm (the suite's joint states) and a
//! `std_msgs/Header` (small). Per payload the result holds the round-trip and one-way latency
//! (median/p99/p99.9/max), lost pongs, and per process and per thread the CPU time and the number of times
//! the thread was scheduled (`/proc/<pid>/task/<tid>/schedstat`), both per round trip: where the wake-ups go.
//!
//! What a hop is made of (vendored rustdds 0.15.1 + coop_runtime; thread names as in the JSON):
//! 1. the node thread: `Publisher::publish` -> ros2-client -> rustdds `DataWriter::write`: CDR into a new
//!    buffer, the sample into the writer's send buffer (a mutex), the writer's doorbell rung (an eventfd);
//! 2. the publisher's `RustDDS Participant N event loop` wakes, builds the RTPS message (DATA + a
//!    piggybacked HEARTBEAT) and sends one UDP datagram per destination locator;
//! 3. the subscriber's event loop wakes on its UDP socket, stores the sample in the reader's cache and
//!    notifies the reader (a socketpair write);
//! 4. the subscriber's `coop_dds_pump` wakes, takes and deserialises the sample, pushes it into the
//!    subscription's channel;
//! 5. the subscriber's node thread wakes.
//!
//! Four thread wake-ups per hop, none of them on a timer: no timer, poll timeout or batching delay lies on
//! the data path (heartbeats run every 100 ms / 1 s, NACK answers after 5 ms, only for repairs). Upstream
//! rustdds adds a fifth: the piggybacked HEARTBEAT asks for an ACKNACK, so the subscriber's event loop sends
//! one datagram back per sample and the publisher's event loop wakes again to take it; the vendored copy no
//! longer asks (third_party/rustdds/PATCHED.md, third change; `COOP_RUSTDDS_ACK_EVERY_SAMPLE=1` restores
//! it, for before/after runs of this benchmark).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, Container, ContainerOptions, Message, Publisher, RosArgs, Subscription};
use serde_json::{json, Value};

use crate::errors::BenchError;

/// Options of `coop-bench hop`.
#[derive(Debug, Clone)]
pub struct HopConfig {
    pub domain: u16,
    pub rate_hz: f64,
    /// Measured window per payload.
    pub seconds: f64,
    /// Pings at the rate before the window (not measured).
    pub warmup_s: f64,
    /// Only these payloads ("joint_state", "small"); empty: both.
    pub only: Vec<String>,
    /// SCHED_FIFO (priority 80) for both processes' threads when permitted.
    pub fifo: bool,
}

impl Default for HopConfig {
    fn default() -> Self {
        HopConfig {
            domain: 18,
            rate_hz: 1000.0,
            seconds: 5.0,
            warmup_s: 1.0,
            only: vec![],
            fifo: false,
        }
    }
}

/// CLOCK_MONOTONIC in nanoseconds (one clock for every process of the host).
pub fn mono_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

fn stamp_now() -> Time {
    let t = mono_ns();
    Time {
        sec: (t / 1_000_000_000) as i32,
        nanosec: (t % 1_000_000_000) as u32,
    }
}

fn stamp_ns(t: &Time) -> u64 {
    t.sec as u64 * 1_000_000_000 + t.nanosec as u64
}

/// A message the hop carries: something with a header stamp.
pub trait Probe: Message + Clone {
    fn make(joints: usize) -> Self;
    fn stamp_mut(&mut self) -> &mut Time;
    fn stamp(&self) -> &Time;
}

impl Probe for JointState {
    fn make(joints: usize) -> Self {
        JointState {
            header: Header {
                stamp: Time::default(),
                frame_id: String::new(),
            },
            name: (1..=joints).map(|j| format!("arm1_joint{j}")).collect(),
            position: (0..joints).map(|j| 0.1 * j as f64).collect(),
            velocity: vec![0.0; joints],
            effort: vec![0.0; joints],
        }
    }
    fn stamp_mut(&mut self) -> &mut Time {
        &mut self.header.stamp
    }
    fn stamp(&self) -> &Time {
        &self.header.stamp
    }
}

impl Probe for Header {
    fn make(_: usize) -> Self {
        Header::default()
    }
    fn stamp_mut(&mut self) -> &mut Time {
        &mut self.stamp
    }
    fn stamp(&self) -> &Time {
        &self.stamp
    }
}

/// The payloads: (name, ping topic, pong topic).
pub const PAYLOADS: [(&str, &str, &str); 2] = [
    (
        "joint_state",
        "/hop/joint_state_ping",
        "/hop/joint_state_pong",
    ),
    ("small", "/hop/small_ping", "/hop/small_pong"),
];

/// Joints of the JointState payload (the suite's arms).
pub const JOINTS: usize = 7;

/// The machine load (`/proc/loadavg`: 1, 5 and 15 min) as a JSON array, null if unreadable: beside every
/// measured figure (`coop-bench run` and `hop`).
pub fn loadavg() -> Value {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| {
            let v: Vec<f64> = s
                .split_whitespace()
                .take(3)
                .filter_map(|x| x.parse().ok())
                .collect();
            json!(v)
        })
        .unwrap_or(Value::Null)
}

fn container(domain: u16) -> Result<Container, BenchError> {
    Container::new(
        RosArgs::default(),
        ContainerOptions {
            domain_id: Some(domain),
            localhost_only: Some(true),
            signal_handlers: false,
        },
    )
    .map_err(|e| BenchError::Usage(format!("hop: container: {e}")))
}

fn rt_err(what: &str, e: impl std::fmt::Display) -> BenchError {
    BenchError::Case {
        case: "hop".into(),
        reason: format!("{what}: {e}"),
    }
}

/// Latency figures (microseconds) of a set of samples in nanoseconds.
pub fn latency_stats(ns: &mut [u64]) -> Value {
    if ns.is_empty() {
        return json!({ "n": 0 });
    }
    ns.sort_unstable();
    let q = |p: f64| {
        let i = ((p * ns.len() as f64).ceil() as usize).clamp(1, ns.len()) - 1;
        ns[i] as f64 / 1e3
    };
    let mean = ns.iter().map(|&x| x as f64).sum::<f64>() / ns.len() as f64 / 1e3;
    json!({
        "n": ns.len(),
        "min": ns[0] as f64 / 1e3,
        "median": q(0.5),
        "p99": q(0.99),
        "p99_9": q(0.999),
        "max": ns[ns.len() - 1] as f64 / 1e3,
        "mean": mean,
    })
}

/// One thread's counters from /proc/<pid>/task/<tid>/{comm,schedstat}.
#[derive(Debug, Clone, Copy, Default)]
pub struct ThreadCounters {
    pub cpu_ns: u64,
    pub runs: u64,
}

/// `schedstat`: "<ns on cpu> <ns waiting> <timeslices>".
pub fn parse_schedstat(s: &str) -> Option<ThreadCounters> {
    let mut f = s.split_whitespace();
    let cpu_ns = f.next()?.parse().ok()?;
    let _wait: u64 = f.next()?.parse().ok()?;
    let runs = f.next()?.parse().ok()?;
    Some(ThreadCounters { cpu_ns, runs })
}

/// Every thread of `pid`: tid -> (name, counters).
pub fn threads_of(pid: u32) -> BTreeMap<u32, (String, ThreadCounters)> {
    let mut out = BTreeMap::new();
    let Ok(dir) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return out;
    };
    for e in dir.flatten() {
        let Some(tid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else {
            continue;
        };
        let p = e.path();
        let name = std::fs::read_to_string(p.join("comm"))
            .map(|s| s.trim().to_string())
            .unwrap_or_default();
        if let Some(c) = std::fs::read_to_string(p.join("schedstat"))
            .ok()
            .and_then(|s| parse_schedstat(&s))
        {
            out.insert(tid, (name, c));
        }
    }
    out
}

/// Per thread name (threads of one name summed): CPU us and runs per round trip between two snapshots.
fn thread_delta(
    a: &BTreeMap<u32, (String, ThreadCounters)>,
    b: &BTreeMap<u32, (String, ThreadCounters)>,
    n: u64,
) -> Value {
    let mut by: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    for (tid, (name, cb)) in b {
        let ca = a.get(tid).map(|x| x.1).unwrap_or_default();
        let e = by.entry(name.clone()).or_default();
        e.0 += cb.cpu_ns.saturating_sub(ca.cpu_ns);
        e.1 += cb.runs.saturating_sub(ca.runs);
    }
    let n = n.max(1) as f64;
    let mut total = (0u64, 0u64);
    let mut threads = serde_json::Map::new();
    for (name, (cpu, runs)) in by {
        total.0 += cpu;
        total.1 += runs;
        if runs == 0 {
            continue;
        }
        threads.insert(
            name,
            json!({ "cpu_us": cpu as f64 / 1e3 / n, "runs": runs as f64 / n }),
        );
    }
    json!({
        "cpu_us": total.0 as f64 / 1e3 / n,
        "runs": total.1 as f64 / n,
        "threads": threads,
    })
}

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

struct Echo {
    child: Child,
    out: BufReader<std::process::ChildStdout>,
}

impl Echo {
    fn start(cfg: &HopConfig) -> Result<Echo, BenchError> {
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

    fn send(&mut self, cmd: &str) -> Result<String, BenchError> {
        let stdin = self.child.stdin.as_mut().expect("piped");
        writeln!(stdin, "{cmd}").map_err(|e| rt_err("hop-echo stdin", e))?;
        stdin.flush().map_err(|e| rt_err("hop-echo stdin", e))?;
        self.line()
    }

    fn pid(&self) -> u32 {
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

/// Runs the benchmark; the JSON result.
pub fn run(cfg: &HopConfig) -> Result<Value, BenchError> {
    let rate_ok = (f64::MIN_POSITIVE..=20_000.0).contains(&cfg.rate_hz);
    if !rate_ok || cfg.seconds.is_nan() || cfg.seconds <= 0.0 {
        return Err(BenchError::Usage(
            "hop: --rate must be in (0, 20000] Hz and --seconds > 0".into(),
        ));
    }
    let load_before = loadavg();
    let mut echo = Echo::start(cfg)?;
    let c = container(cfg.domain)?;
    let node = c.node("hop_ping").build().map_err(|e| rt_err("node", e))?;
    if cfg.fifo {
        let _ = coop_runtime::realtime::set_current_thread_fifo(80);
    }
    let mut results = serde_json::Map::new();
    for p in PAYLOADS {
        if !cfg.only.is_empty() && !cfg.only.iter().any(|o| o == p.0) {
            continue;
        }
        let v = match p.0 {
            "joint_state" => measure::<JointState>(cfg, &node, &mut echo, p)?,
            _ => measure::<Header>(cfg, &node, &mut echo, p)?,
        };
        results.insert(p.0.into(), v);
    }
    c.close(Duration::from_millis(50));
    drop(echo);
    Ok(json!({
        "schema": "coop_bench_hop/1",
        "what": "round trip pinger -> echo -> pinger over DDS between two containers (two processes), \
                 coop_runtime Publisher -> Subscription each way; one round trip = two hops",
        "qos": "reliable, keep-last 10, volatile (qos::reliable_state)",
        "rate_hz": cfg.rate_hz,
        "seconds": cfg.seconds,
        "fifo": cfg.fifo,
        "domain": cfg.domain,
        "machine": {
            "cores": std::thread::available_parallelism().map_or(0, |n| n.get()),
            "load_before": load_before,
            "load_after": loadavg(),
        },
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "payloads": results,
    }))
}

fn measure<T: Probe>(
    cfg: &HopConfig,
    node: &coop_runtime::NodeHandle,
    echo: &mut Echo,
    p: (&str, &str, &str),
) -> Result<Value, BenchError> {
    let ping = node
        .publisher::<T>(p.1, qos::reliable_state())
        .map_err(|e| rt_err("publisher", e))?;
    let pong = node
        .subscription::<T>(p.2, qos::reliable_state())
        .map_err(|e| rt_err("subscription", e))?;
    let mut msg = T::make(JOINTS);
    let bytes = coop_msgs::cdr::to_cdr(&msg).map(|b| b.len()).unwrap_or(0);
    // Discovery: ping every 20 ms until a pong comes back (60 s: a loaded machine).
    let t0 = Instant::now();
    loop {
        if t0.elapsed() > Duration::from_secs(60) {
            return Err(rt_err(p.0, "no pong within 60 s (discovery)"));
        }
        *msg.stamp_mut() = stamp_now();
        ping.publish(msg.clone())
            .map_err(|e| rt_err("publish", e))?;
        if pong.recv_timeout(Duration::from_millis(20)).is_some() {
            break;
        }
    }
    let period = Duration::from_secs_f64(1.0 / cfg.rate_hz);
    let mut rtt: Vec<u64> = Vec::with_capacity((cfg.rate_hz * cfg.seconds) as usize + 16);
    let mut publish_ns: Vec<u64> = Vec::with_capacity(rtt.capacity());
    // Warm-up at the rate, then drain, mark the echo, and the measured window.
    let (_, _, _) = pace(&ping, &pong, &mut msg, period, cfg.warmup_s, None, None);
    drain(&pong, Duration::from_millis(300));
    let m = echo.send(&format!("mark {}", p.0))?;
    if m != "marked" {
        return Err(rt_err("hop-echo", format!("expected 'marked', got '{m}'")));
    }
    let (me, other) = (std::process::id(), echo.pid());
    let (ta, oa) = (threads_of(me), threads_of(other));
    let w0 = Instant::now();
    let (sent, mut received, errors) = pace(
        &ping,
        &pong,
        &mut msg,
        period,
        cfg.seconds,
        Some(&mut rtt),
        Some(&mut publish_ns),
    );
    // Late pongs (up to 1 s).
    let end = Instant::now() + Duration::from_secs(1);
    while received < sent {
        match pong.recv_deadline(end) {
            Some(m) => {
                rtt.push(mono_ns().saturating_sub(stamp_ns(m.stamp())));
                received += 1;
            }
            None => break,
        }
    }
    let wall = w0.elapsed().as_secs_f64();
    let (tb, ob) = (threads_of(me), threads_of(other));
    let one_way_line = echo.send("report")?;
    let one_way: Value =
        serde_json::from_str(&one_way_line).map_err(|e| rt_err("hop-echo report", e))?;
    let n = received.max(1);
    let mut rtt_v = latency_stats(&mut rtt);
    rtt_v["late_over_period"] = json!(rtt
        .iter()
        .filter(|&&x| x > period.as_nanos() as u64)
        .count());
    Ok(json!({
        "type": T::type_name(),
        "cdr_bytes": bytes,
        "sent": sent,
        "received": received,
        "lost": sent - received,
        "publish_errors": errors,
        "window_s": wall,
        "round_trip_us": rtt_v,
        "one_way_ping_us": one_way[p.0].clone(),
        "publish_call_us": latency_stats(&mut publish_ns),
        "per_round_trip": {
            "pinger": thread_delta(&ta, &tb, n),
            "echo": thread_delta(&oa, &ob, n),
        },
    }))
}

fn drain<T: Probe>(pong: &Subscription<T>, quiet: Duration) {
    while pong.recv_timeout(quiet).is_some() {}
}

/// Publishes a ping every `period` for `seconds` (absolute deadlines: a late tick does not shift the
/// next), collecting pongs in between. Returns (sent, received, publish errors).
fn pace<T: Probe>(
    ping: &Publisher<T>,
    pong: &Subscription<T>,
    msg: &mut T,
    period: Duration,
    seconds: f64,
    mut rtt: Option<&mut Vec<u64>>,
    mut publish_ns: Option<&mut Vec<u64>>,
) -> (u64, u64, u64) {
    let n = (seconds / period.as_secs_f64()).round() as u64;
    let start = Instant::now();
    let (mut sent, mut received, mut errors) = (0u64, 0u64, 0u64);
    for k in 0..n {
        let tick = start + period * k as u32;
        // Pongs until this tick.
        while let Some(m) = pong.recv_deadline(tick) {
            received += 1;
            if let Some(r) = rtt.as_deref_mut() {
                r.push(mono_ns().saturating_sub(stamp_ns(m.stamp())));
            }
        }
        let t = mono_ns();
        *msg.stamp_mut() = Time {
            sec: (t / 1_000_000_000) as i32,
            nanosec: (t % 1_000_000_000) as u32,
        };
        let r = ping.publish(msg.clone());
        if let Some(p) = publish_ns.as_deref_mut() {
            p.push(mono_ns() - t);
        }
        match r {
            Ok(()) => sent += 1,
            Err(_) => errors += 1,
        }
    }
    (sent, received, errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedstat_parses_cpu_and_runs() {
        let c = parse_schedstat("86732862 122865546 216\n").unwrap();
        assert_eq!((c.cpu_ns, c.runs), (86732862, 216));
        assert!(parse_schedstat("12 x").is_none());
    }

    #[test]
    fn latency_stats_of_known_samples() {
        let mut v: Vec<u64> = (1..=1000).map(|i| i * 1000).collect();
        let s = latency_stats(&mut v);
        assert_eq!(s["n"], 1000);
        assert_eq!(s["median"], 500.0);
        assert_eq!(s["p99"], 990.0);
        assert_eq!(s["p99_9"], 999.0);
        assert_eq!(s["max"], 1000.0);
        assert_eq!(s["min"], 1.0);
        assert!((s["mean"].as_f64().unwrap() - 500.5).abs() < 1e-9);
        assert_eq!(latency_stats(&mut [])["n"], 0);
    }

    #[test]
    fn stamps_round_trip_the_monotonic_clock() {
        let a = mono_ns();
        let t = stamp_now();
        let b = mono_ns();
        let s = stamp_ns(&t);
        assert!(a <= s && s <= b);
    }

    #[test]
    fn own_threads_are_listed_with_counters() {
        let t = threads_of(std::process::id());
        assert!(!t.is_empty());
        assert!(t.values().any(|(_, c)| c.runs > 0));
    }
}

//! The measuring side of `coop-bench hop`: the pinger. [`run`] starts the echo, measures each payload
//! (discovery, warm-up, the paced measured window, late pongs) and assembles the JSON report; the latency
//! statistics ([`latency_stats`]) and the per-thread CPU and wake-up counters of both processes
//! ([`threads_of`], from `/proc/<pid>/task/<tid>/schedstat`).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_runtime::{qos, Publisher, Subscription};
use serde_json::{json, Value};

use super::echo::Echo;
use super::{
    container, loadavg, mono_ns, rt_err, stamp_now, stamp_ns, HopConfig, Probe, JOINTS, PAYLOADS,
};
use crate::errors::BenchError;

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
    fn own_threads_are_listed_with_counters() {
        let t = threads_of(std::process::id());
        assert!(!t.is_empty());
        assert!(t.values().any(|(_, c)| c.runs > 0));
    }
}

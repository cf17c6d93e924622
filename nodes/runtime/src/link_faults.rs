//! Link faults: loss, delay, jitter and reordering injected where a message crosses a link.
//!
//! A link is the DDS boundary: a message between two nodes of one container is handed over in
//! memory and never crosses one, so faults apply only to what a container's subscriptions take
//! from DDS (`DdsSubItem::on_ready`, on the pump thread), after rustdds delivered it. To the node
//! a lost message is lost for good, as a UDP datagram on the paper's wireless link: reliable QoS
//! has already acknowledged it, so DDS does not resend it (in lockstep the suite's own resend of a
//! step covers it; in realtime the receiver holds its last input).
//!
//! # Configuration (per process)
//!
//! Environment variable `COOP_LINK_FAULTS`: rules separated by `;`, each `GLOB:key=value,...`:
//!
//! ```text
//! COOP_LINK_FAULTS='/object/*:loss=0.05,delay=5ms;/arm1/wrench:loss=1%,delay=2ms,jitter=1ms;seed=7'
//! ```
//!
//! - `GLOB`: a resolved topic name (`/object/desired_twist`) with `*` (any characters, `/`
//!   included) and `?` (one character). The first rule that matches a topic is its rule.
//! - `loss=P`: probability that a message is lost (`0.05` or `5%`): dropped for good, as a UDP
//!   datagram (the paper's link for the desired trajectory).
//! - `retransmit=D`: a lost message is not dropped but arrives `D` later, and the messages behind
//!   it wait for it: what a reliable DDS reader sees when the writer resends a lost sample after a
//!   NACK (in order, head-of-line blocking; rustdds's standalone heartbeat period is 100 ms).
//! - `delay=D`: fixed delay (`5ms`, `500us`, `0.005s`, `2000ns`; a unit is required).
//! - `jitter=D`: plus a uniform random delay in `[0, D]`. Jitter never reorders (a message is
//!   never released before the one received before it), as on a single network path.
//! - `reorder=P`: probability that a message is held back and released right after the next
//!   message of that subscription (a swap of two neighbours), or after `hold` if none comes.
//! - `hold=D`: how long a reordered message waits for its successor (default: delay + jitter
//!   + 10 ms), so that a stream that pauses (lockstep) does not keep it forever.
//! - `seed=N` (an entry of its own, or `COOP_LINK_FAULTS_SEED`): the seed of the random streams
//!   (default 1). Each subscription draws from its own stream, seeded from the seed, the topic and
//!   the node's name: the n-th message a node takes from a topic meets the same fate in every run.
//!
//! Delay is wall-clock time in both modes, as on a real link (lockstep waits for it). The delayed
//! messages wait in a per-subscription queue; one timer thread per container (a deadline heap and
//! a condition variable, no polling) pushes each into the subscription's queue when it is due.
//! Nothing is allocated per message beyond what the message owns (queues are preallocated and
//! grow only past their capacity).
//!
//! `COOP_LINK_FAULTS_REPORT=DIR` also writes the counts as JSON to `DIR/link_faults_<pid>.json`
//! when the container closes; the counts are printed to stderr at close in any case.

use std::cmp::{Ordering as CmpOrdering, Reverse};
use std::collections::BinaryHeap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::pubsub::Sink;

/// Environment variable holding the rules.
pub const ENV_RULES: &str = "COOP_LINK_FAULTS";
/// Environment variable holding the seed (a `seed=` entry of the rules wins).
pub const ENV_SEED: &str = "COOP_LINK_FAULTS_SEED";
/// Environment variable naming a directory for the JSON counts.
pub const ENV_REPORT: &str = "COOP_LINK_FAULTS_REPORT";

/// Extra time a reordered message waits for its successor beyond delay + jitter (default `hold`).
const DEFAULT_HOLD_MARGIN: Duration = Duration::from_millis(10);
const LINE_CAPACITY: usize = 64;
const TIMER_CAPACITY: usize = 1024;

/// A malformed fault specification: which entry and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("link fault entry '{entry}': {reason}")]
pub struct LinkFaultError {
    pub entry: String,
    pub reason: String,
}

/// What one rule does to each message of the topics it matches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFaultSpec {
    /// Probability of a drop, in [0, 1].
    pub loss: f64,
    /// Fixed delay.
    pub delay: Duration,
    /// Upper bound of the uniform extra delay.
    pub jitter: Duration,
    /// Probability that a message is swapped with its successor, in [0, 1].
    pub reorder: f64,
    /// Longest wait of a reordered message for its successor.
    pub hold: Duration,
    /// A lost message is resent after this instead of being dropped (reliable-link model).
    pub retransmit: Option<Duration>,
}

impl Default for LinkFaultSpec {
    fn default() -> Self {
        LinkFaultSpec {
            loss: 0.0,
            delay: Duration::ZERO,
            jitter: Duration::ZERO,
            reorder: 0.0,
            hold: DEFAULT_HOLD_MARGIN,
            retransmit: None,
        }
    }
}

/// A topic glob and its faults.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFaultRule {
    pub pattern: String,
    pub spec: LinkFaultSpec,
}

/// Every rule of a process and the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFaultConfig {
    pub seed: u64,
    pub rules: Vec<LinkFaultRule>,
}

impl Default for LinkFaultConfig {
    fn default() -> Self {
        LinkFaultConfig {
            seed: 1,
            rules: vec![],
        }
    }
}

/// A duration with its unit: `5ms`, `500us`, `0.005s`, `2000ns`.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let s = s.trim();
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = s.strip_suffix("ns") {
        (n, 1e-9)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else {
        return Err(format!(
            "'{s}' has no unit (expected e.g. 5ms, 500us, 0.005s, 2000ns)"
        ));
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number with a unit"))?;
    if !v.is_finite() || v < 0.0 || v * scale > 3600.0 {
        return Err(format!("'{s}' must be between 0 and 1 h"));
    }
    Ok(Duration::from_secs_f64(v * scale))
}

/// A probability: `0.05` or `5%`.
pub fn parse_probability(s: &str) -> Result<f64, String> {
    let s = s.trim();
    let (num, scale) = match s.strip_suffix('%') {
        Some(n) => (n, 0.01),
        None => (s, 1.0),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a probability (0.05 or 5%)"))?;
    let p = v * scale;
    if !(0.0..=1.0).contains(&p) {
        return Err(format!("'{s}' is outside [0, 1]"));
    }
    Ok(p)
}

impl LinkFaultConfig {
    /// Parses the `COOP_LINK_FAULTS` syntax (see the module doc). Empty text: no rules.
    pub fn parse(text: &str) -> Result<LinkFaultConfig, LinkFaultError> {
        let mut cfg = LinkFaultConfig::default();
        for entry in text.split(';').map(str::trim).filter(|e| !e.is_empty()) {
            let err = |reason: String| LinkFaultError {
                entry: entry.to_string(),
                reason,
            };
            if let Some(v) = entry.strip_prefix("seed=") {
                cfg.seed = v
                    .trim()
                    .parse()
                    .map_err(|_| err(format!("seed '{v}' is not an unsigned integer")))?;
                continue;
            }
            let (pattern, kvs) = entry
                .split_once(':')
                .ok_or_else(|| err("expected TOPIC_GLOB:key=value,... or seed=N".into()))?;
            let pattern = pattern.trim();
            if !pattern.starts_with('/') && !pattern.starts_with('*') {
                return Err(err(format!(
                    "topic glob '{pattern}' must be an absolute topic name (start with / or *)"
                )));
            }
            let mut spec = LinkFaultSpec::default();
            let mut hold = None;
            let mut any = false;
            for kv in kvs.split(',').map(str::trim).filter(|k| !k.is_empty()) {
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| err(format!("'{kv}' is not key=value")))?;
                let v = v.trim();
                let bad = |r: String| err(format!("{}: {r}", k.trim()));
                match k.trim() {
                    "loss" => spec.loss = parse_probability(v).map_err(bad)?,
                    "reorder" => spec.reorder = parse_probability(v).map_err(bad)?,
                    "delay" => spec.delay = parse_duration(v).map_err(bad)?,
                    "jitter" => spec.jitter = parse_duration(v).map_err(bad)?,
                    "hold" => hold = Some(parse_duration(v).map_err(bad)?),
                    "retransmit" => spec.retransmit = Some(parse_duration(v).map_err(bad)?),
                    other => {
                        return Err(err(format!(
                        "unknown key '{other}' (expected loss, delay, jitter, reorder, hold, retransmit)"
                    )))
                    }
                }
                any = true;
            }
            if !any {
                return Err(err("no faults given (loss, delay, jitter, reorder)".into()));
            }
            spec.hold = hold.unwrap_or(spec.delay + spec.jitter + DEFAULT_HOLD_MARGIN);
            cfg.rules.push(LinkFaultRule {
                pattern: pattern.to_string(),
                spec,
            });
        }
        Ok(cfg)
    }

    /// From `COOP_LINK_FAULTS` (and `COOP_LINK_FAULTS_SEED`); `None` when unset or empty.
    pub fn from_env() -> Result<Option<LinkFaultConfig>, crate::RuntimeError> {
        let text = std::env::var(ENV_RULES).unwrap_or_default();
        if text.trim().is_empty() {
            return Ok(None);
        }
        let env_err = |var: &'static str, value: String, reason: String| crate::RuntimeError::Env {
            var,
            value,
            reason,
        };
        let seed_entry = text.split(';').any(|e| e.trim_start().starts_with("seed="));
        let mut cfg = LinkFaultConfig::parse(&text)
            .map_err(|e| env_err(ENV_RULES, text.clone(), e.to_string()))?;
        if !seed_entry {
            if let Ok(s) = std::env::var(ENV_SEED) {
                if !s.trim().is_empty() {
                    cfg.seed = s.trim().parse().map_err(|_| {
                        env_err(ENV_SEED, s.clone(), "expected an unsigned integer".into())
                    })?;
                }
            }
        }
        Ok(Some(cfg))
    }

    /// The first rule whose glob matches `topic`.
    pub fn rule_for(&self, topic: &str) -> Option<&LinkFaultRule> {
        self.rules.iter().find(|r| glob_match(&r.pattern, topic))
    }
}

/// `*` matches any run of characters (`/` included), `?` one character.
pub fn glob_match(pattern: &str, text: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let t: Vec<char> = text.chars().collect();
    let (mut pi, mut ti) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while ti < t.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == t[ti]) {
            pi += 1;
            ti += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ti));
            pi += 1;
        } else if let Some((sp, st)) = star {
            pi = sp + 1;
            ti = st + 1;
            star = Some((sp, st + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|c| *c == '*')
}

/// SplitMix64: small, fast, reproducible; good enough for fault draws.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The seed of one subscription's stream.
pub fn stream_seed(seed: u64, topic: &str, node: &str) -> u64 {
    let mut m = SplitMix64::new(seed ^ fnv1a(topic) ^ fnv1a(node).rotate_left(29));
    m.next_u64()
}

/// The fate of one message, drawn before it is scheduled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Dropped for good.
    pub lost: bool,
    /// Lost and resent (`retransmit`): its delay includes the resend time.
    pub retransmitted: bool,
    /// Fixed delay + this message's jitter (+ the resend time).
    pub delay: Duration,
    pub reorder: bool,
}

/// Draws a verdict per message from a spec and a seeded stream (three draws per message, always,
/// so that the streams stay aligned whatever the spec).
#[derive(Debug, Clone)]
pub struct Decider {
    spec: LinkFaultSpec,
    rng: SplitMix64,
}

impl Decider {
    pub fn new(spec: LinkFaultSpec, stream_seed: u64) -> Self {
        Decider {
            spec,
            rng: SplitMix64::new(stream_seed),
        }
    }
    pub fn spec(&self) -> &LinkFaultSpec {
        &self.spec
    }
    pub fn decide(&mut self) -> Verdict {
        let (u_loss, u_jit, u_re) = (
            self.rng.next_f64(),
            self.rng.next_f64(),
            self.rng.next_f64(),
        );
        let lost = u_loss < self.spec.loss;
        let delay = self.spec.delay + self.spec.jitter.mul_f64(u_jit);
        match (lost, self.spec.retransmit) {
            (true, Some(r)) => Verdict {
                lost: false,
                retransmitted: true,
                delay: delay + r,
                reorder: false,
            },
            _ => Verdict {
                lost,
                retransmitted: false,
                delay,
                reorder: u_re < self.spec.reorder,
            },
        }
    }
}

/// What happened on one subscription.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkCounts {
    /// Messages taken from DDS.
    pub received: u64,
    pub dropped: u64,
    /// Lost and resent (`retransmit`), hence late.
    pub retransmitted: u64,
    /// Messages released later than received (delay or jitter > 0).
    pub delayed: u64,
    /// Messages held back to be released after their successor.
    pub reordered: u64,
    /// Of those, released by the `hold` bound because no successor came in time.
    pub reorder_timeouts: u64,
    /// Messages handed to the subscription's queue.
    pub delivered: u64,
}

struct Pending<T> {
    due: Instant,
    seq: u64,
    msg: T,
}

impl<T> PartialEq for Pending<T> {
    fn eq(&self, o: &Self) -> bool {
        self.due == o.due && self.seq == o.seq
    }
}
impl<T> Eq for Pending<T> {}
impl<T> PartialOrd for Pending<T> {
    fn partial_cmp(&self, o: &Self) -> Option<CmpOrdering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for Pending<T> {
    /// Reversed: the max-heap's top is the earliest (due, seq).
    fn cmp(&self, o: &Self) -> CmpOrdering {
        (o.due, o.seq).cmp(&(self.due, self.seq))
    }
}

/// The schedule of one subscription (no DDS, no thread: unit-testable): admits messages with their
/// verdicts, releases them through `out` in order of (due time, arrival).
pub struct DelayLine<T> {
    heap: BinaryHeap<Pending<T>>,
    held: Option<Pending<T>>,
    seq: u64,
    /// Due time of the last scheduled message (jitter never releases before it).
    last_due: Option<Instant>,
    hold: Duration,
    counts: LinkCounts,
}

impl<T> DelayLine<T> {
    pub fn new(hold: Duration) -> Self {
        DelayLine {
            heap: BinaryHeap::with_capacity(LINE_CAPACITY),
            held: None,
            seq: 0,
            last_due: None,
            hold,
            counts: LinkCounts::default(),
        }
    }

    pub fn counts(&self) -> LinkCounts {
        self.counts
    }

    /// Messages waiting (delayed or held).
    pub fn pending(&self) -> usize {
        self.heap.len() + usize::from(self.held.is_some())
    }

    fn next_seq(&mut self) -> u64 {
        self.seq += 1;
        self.seq
    }

    /// Takes one message received at `now`. Messages due now go to `out` at once; returns the due
    /// time the timer must wake up for, if something was queued.
    pub fn admit(
        &mut self,
        msg: T,
        v: Verdict,
        now: Instant,
        out: &mut impl FnMut(T),
    ) -> Option<Instant> {
        self.counts.received += 1;
        if v.lost {
            self.counts.dropped += 1;
            return None;
        }
        let mut due = now + v.delay;
        if let Some(last) = self.last_due {
            due = due.max(last);
        }
        if v.delay > Duration::ZERO {
            self.counts.delayed += 1;
        }
        if v.retransmitted {
            self.counts.retransmitted += 1;
        }
        if v.reorder && self.held.is_none() {
            self.counts.reordered += 1;
            let seq = self.next_seq();
            let until = due.max(now + self.hold);
            self.held = Some(Pending {
                due: until,
                seq,
                msg,
            });
            return Some(until);
        }
        self.last_due = Some(due);
        let mut wake = None;
        if due <= now && self.heap.is_empty() {
            self.counts.delivered += 1;
            out(msg);
        } else {
            let seq = self.next_seq();
            self.heap.push(Pending { due, seq, msg });
            wake = Some(due);
        }
        if let Some(h) = self.held.take() {
            // the held one goes right after this one
            if wake.is_none() {
                self.counts.delivered += 1;
                out(h.msg);
            } else {
                let seq = self.next_seq();
                self.heap.push(Pending {
                    due,
                    seq,
                    msg: h.msg,
                });
            }
        }
        wake
    }

    /// Releases everything due at `now` in order; returns the next due time.
    pub fn release_due(&mut self, now: Instant, out: &mut impl FnMut(T)) -> Option<Instant> {
        while self.heap.peek().is_some_and(|p| p.due <= now) {
            let p = self.heap.pop().expect("peeked");
            self.counts.delivered += 1;
            out(p.msg);
        }
        if self.held.as_ref().is_some_and(|h| h.due <= now) {
            let h = self.held.take().expect("checked");
            self.counts.reorder_timeouts += 1;
            self.counts.delivered += 1;
            self.last_due = Some(self.last_due.map_or(h.due, |l| l.max(h.due)));
            out(h.msg);
        }
        self.next_due()
    }

    pub fn next_due(&self) -> Option<Instant> {
        match (
            self.heap.peek().map(|p| p.due),
            self.held.as_ref().map(|h| h.due),
        ) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// One faulty subscription as the timer sees it.
pub(crate) trait Line: Send + Sync {
    /// Pushes what is due into the subscription's queue.
    fn release(&self, now: Instant);
    fn report(&self) -> LineReport;
}

/// The counts of one subscription, for the exit report.
#[derive(Debug, Clone, PartialEq)]
pub struct LineReport {
    pub topic: String,
    pub node: String,
    pub pattern: String,
    pub counts: LinkCounts,
    /// Still waiting when the container closed (lost with it).
    pub pending: u64,
}

struct LineState<T> {
    decider: Decider,
    line: DelayLine<T>,
}

/// A subscription's fault line: the decider and schedule, the sink it feeds, the timer it uses.
pub(crate) struct FaultLine<T> {
    state: Mutex<LineState<T>>,
    sink: Sink<T>,
    timer: Arc<TimerShared>,
    id: usize,
    topic: String,
    node: String,
    pattern: String,
}

impl<T: Send + 'static> FaultLine<T> {
    /// Takes one message from DDS (pump thread). False when the subscription is gone.
    pub(crate) fn admit(&self, msg: T) -> bool {
        let now = Instant::now();
        let mut alive = true;
        let wake = {
            let mut st = self.state.lock().unwrap();
            let v = st.decider.decide();
            let sink = &self.sink;
            st.line.admit(msg, v, now, &mut |m| alive &= sink.push(m))
        };
        if let Some(due) = wake {
            self.timer.schedule(due, self.id);
        }
        alive && self.sink.is_alive()
    }
}

impl<T: Send + 'static> Line for FaultLine<T> {
    fn release(&self, now: Instant) {
        let mut st = self.state.lock().unwrap();
        let sink = &self.sink;
        st.line.release_due(now, &mut |m| {
            sink.push(m);
        });
    }

    fn report(&self) -> LineReport {
        let st = self.state.lock().unwrap();
        LineReport {
            topic: self.topic.clone(),
            node: self.node.clone(),
            pattern: self.pattern.clone(),
            counts: st.line.counts(),
            pending: st.line.pending() as u64,
        }
    }
}

struct TimerState {
    heap: BinaryHeap<Reverse<(Instant, usize)>>,
    stop: bool,
}

pub(crate) struct TimerShared {
    state: Mutex<TimerState>,
    cv: Condvar,
    lines: Mutex<Vec<Arc<dyn Line>>>,
}

impl TimerShared {
    fn schedule(&self, due: Instant, line: usize) {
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
        let line = Arc::new(FaultLine {
            state: Mutex::new(LineState {
                decider: Decider::new(rule.spec, stream_seed(self.cfg.seed, topic, node)),
                line: DelayLine::new(rule.spec.hold),
            }),
            sink: sink.clone(),
            timer: Arc::clone(&self.timer),
            id: lines.len(),
            topic: topic.to_string(),
            node: node.to_string(),
            pattern: rule.pattern.clone(),
        });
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

/// One human-readable line of counts.
pub fn summary_line(r: &LineReport) -> String {
    let c = &r.counts;
    let pct = |n: u64| {
        if c.received == 0 {
            0.0
        } else {
            100.0 * n as f64 / c.received as f64
        }
    };
    format!(
        "{} -> {} (rule '{}'): received {}, dropped {} ({:.2} %), retransmitted {}, delayed {}, reordered {} ({:.2} %, {} by the hold bound), delivered {}, pending at exit {}",
        r.topic,
        r.node,
        r.pattern,
        c.received,
        c.dropped,
        pct(c.dropped),
        c.retransmitted,
        c.delayed,
        c.reordered,
        pct(c.reordered),
        c.reorder_timeouts,
        c.delivered,
        r.pending
    )
}

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The counts as JSON: `{"pid", "seed", "rules": [...], "lines": [...]}`.
pub fn reports_json(cfg: &LinkFaultConfig, reports: &[LineReport]) -> String {
    let mut o = String::new();
    let _ = write!(
        o,
        "{{\"pid\": {}, \"seed\": {}, \"rules\": [",
        std::process::id(),
        cfg.seed
    );
    for (i, r) in cfg.rules.iter().enumerate() {
        let s = &r.spec;
        let _ = write!(
            o,
            "{}{{\"pattern\": {}, \"loss\": {}, \"delay_s\": {}, \"jitter_s\": {}, \"reorder\": {}, \"hold_s\": {}, \"retransmit_s\": {}}}",
            if i > 0 { ", " } else { "" },
            json_str(&r.pattern),
            s.loss,
            s.delay.as_secs_f64(),
            s.jitter.as_secs_f64(),
            s.reorder,
            s.hold.as_secs_f64(),
            s.retransmit
                .map_or("null".to_string(), |r| r.as_secs_f64().to_string())
        );
    }
    o.push_str("], \"lines\": [");
    for (i, r) in reports.iter().enumerate() {
        let c = &r.counts;
        let _ = write!(
            o,
            "{}{{\"topic\": {}, \"node\": {}, \"pattern\": {}, \"received\": {}, \"dropped\": {}, \"retransmitted\": {}, \"delayed\": {}, \"reordered\": {}, \"reorder_timeouts\": {}, \"delivered\": {}, \"pending\": {}}}",
            if i > 0 { ", " } else { "" },
            json_str(&r.topic),
            json_str(&r.node),
            json_str(&r.pattern),
            c.received,
            c.dropped,
            c.retransmitted,
            c.delayed,
            c.reordered,
            c.reorder_timeouts,
            c.delivered,
            r.pending
        );
    }
    o.push_str("]}\n");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    fn verdict(lost: bool, delay_ms: u64, reorder: bool) -> Verdict {
        Verdict {
            lost,
            retransmitted: false,
            delay: ms(delay_ms),
            reorder,
        }
    }

    #[test]
    fn parses_the_documented_syntax() {
        let c = LinkFaultConfig::parse(
            "/object/*:loss=0.05,delay=5ms; /arm1/wrench:loss=1%,delay=2ms,jitter=500us,reorder=0.1,hold=30ms;seed=7",
        )
        .unwrap();
        assert_eq!(c.seed, 7);
        assert_eq!(c.rules.len(), 2);
        assert_eq!(c.rules[0].pattern, "/object/*");
        assert_eq!(c.rules[0].spec.loss, 0.05);
        assert_eq!(c.rules[0].spec.delay, ms(5));
        assert_eq!(c.rules[0].spec.jitter, Duration::ZERO);
        assert_eq!(
            c.rules[0].spec.hold,
            ms(15),
            "default hold = delay + jitter + 10 ms"
        );
        let s = c.rules[1].spec;
        assert!((s.loss - 0.01).abs() < 1e-15);
        assert_eq!(s.jitter, Duration::from_micros(500));
        assert_eq!(s.reorder, 0.1);
        assert_eq!(s.hold, ms(30));
        assert_eq!(
            LinkFaultConfig::parse("/a:delay=0.25s").unwrap().rules[0]
                .spec
                .delay,
            ms(250)
        );
        assert_eq!(LinkFaultConfig::parse("  ").unwrap().rules.len(), 0);
    }

    #[test]
    fn refuses_bad_entries_naming_them() {
        for (text, needle) in [
            ("/a:loss=1.5", "outside [0, 1]"),
            ("/a:loss=abc", "not a probability"),
            ("/a:delay=5", "no unit"),
            ("/a:delay=-5ms", "between 0 and 1 h"),
            ("/a:drop=0.1", "unknown key 'drop'"),
            ("/a:loss", "not key=value"),
            ("/a:", "no faults given"),
            ("object/x:loss=0.1", "absolute topic name"),
            ("/a loss=0.1", "expected TOPIC_GLOB"),
            ("seed=-3", "not an unsigned integer"),
        ] {
            let e = LinkFaultConfig::parse(text).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains(needle), "{text}: {msg}");
            assert!(msg.contains("link fault entry"), "{msg}");
        }
    }

    #[test]
    fn globs() {
        assert!(glob_match("/object/*", "/object/desired_twist"));
        assert!(glob_match("/object/*", "/object/"));
        assert!(!glob_match("/object/*", "/objects/x"));
        assert!(glob_match("*/wrench", "/arm1/wrench"));
        assert!(glob_match("/arm?/wrench", "/arm3/wrench"));
        assert!(!glob_match("/arm?/wrench", "/arm12/wrench"));
        assert!(glob_match("/*/joint_*", "/arm1/joint_states"));
        assert!(glob_match("*", "/tf"));
        assert!(!glob_match("/tf", "/tf_static"));
        assert!(glob_match("/a*b*c", "/aXbYbZc"));
        let c = LinkFaultConfig::parse("/object/pose:loss=0.5;/object/*:loss=0.1").unwrap();
        assert_eq!(
            c.rule_for("/object/pose").unwrap().spec.loss,
            0.5,
            "first rule wins"
        );
        assert_eq!(c.rule_for("/object/desired_pose").unwrap().spec.loss, 0.1);
        assert!(c.rule_for("/clock").is_none());
    }

    #[test]
    fn decider_rates_match_the_spec_and_streams_are_reproducible() {
        let spec = LinkFaultSpec {
            loss: 0.05,
            delay: ms(5),
            jitter: ms(2),
            reorder: 0.02,
            hold: ms(17),
            retransmit: None,
        };
        let seed = stream_seed(1, "/object/desired_twist", "/arm1/arm");
        let mut d = Decider::new(spec, seed);
        let n = 200_000;
        let (mut lost, mut re) = (0u64, 0u64);
        let (mut dmin, mut dmax, mut dsum) = (Duration::MAX, Duration::ZERO, 0.0);
        let first: Vec<Verdict> = (0..50).map(|_| d.decide()).collect();
        for _ in 0..n {
            let v = d.decide();
            lost += v.lost as u64;
            re += v.reorder as u64;
            dmin = dmin.min(v.delay);
            dmax = dmax.max(v.delay);
            dsum += v.delay.as_secs_f64();
        }
        // binomial: sigma = sqrt(n p (1-p)) ~ 97 for p = 0.05; 5 sigma
        assert!(
            (lost as f64 - 0.05 * n as f64).abs() < 5.0 * 97.5,
            "lost {lost}"
        );
        assert!(
            (re as f64 - 0.02 * n as f64).abs() < 5.0 * 62.6,
            "reordered {re}"
        );
        assert!(dmin >= ms(5) && dmax <= ms(7), "{dmin:?} {dmax:?}");
        assert!(
            (dsum / n as f64 - 0.006).abs() < 2e-5,
            "mean delay {}",
            dsum / n as f64
        );
        // same seed, same stream; another node or topic, another stream
        let mut again = Decider::new(spec, seed);
        let second: Vec<Verdict> = (0..50).map(|_| again.decide()).collect();
        assert_eq!(first, second);
        let mut other = Decider::new(spec, stream_seed(1, "/object/desired_twist", "/arm2/arm"));
        let third: Vec<Verdict> = (0..50).map(|_| other.decide()).collect();
        assert_ne!(first, third);
        assert_ne!(seed, stream_seed(2, "/object/desired_twist", "/arm1/arm"));
    }

    #[test]
    fn no_faults_passes_through_at_once() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        for i in 0..5 {
            assert_eq!(
                l.admit(i, verdict(false, 0, false), t0, &mut |m| got.push(m)),
                None
            );
        }
        assert_eq!(got, vec![0, 1, 2, 3, 4]);
        assert_eq!(l.counts().delivered, 5);
        assert_eq!(l.counts().delayed, 0);
    }

    #[test]
    fn loss_drops_and_counts() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        for i in 0..6 {
            l.admit(i, verdict(i % 3 == 1, 0, false), t0, &mut |m| got.push(m));
        }
        assert_eq!(got, vec![0, 2, 3, 5]);
        let c = l.counts();
        assert_eq!((c.received, c.dropped, c.delivered), (6, 2, 4));
    }

    #[test]
    fn delay_releases_at_the_due_time_in_order() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        // received 1 ms apart, 5 ms delay
        for i in 0..4u64 {
            let due = l.admit(i, verdict(false, 5, false), t0 + ms(i), &mut |m| {
                got.push(m)
            });
            assert_eq!(due, Some(t0 + ms(i + 5)));
        }
        assert!(got.is_empty());
        assert_eq!(
            l.release_due(t0 + ms(4), &mut |m| got.push(m)),
            Some(t0 + ms(5))
        );
        assert!(got.is_empty(), "nothing before its due time");
        assert_eq!(
            l.release_due(t0 + ms(6), &mut |m| got.push(m)),
            Some(t0 + ms(7))
        );
        assert_eq!(got, vec![0, 1]);
        assert_eq!(l.release_due(t0 + ms(100), &mut |m| got.push(m)), None);
        assert_eq!(got, vec![0, 1, 2, 3]);
        assert_eq!(l.counts().delayed, 4);
        assert_eq!(l.pending(), 0);
    }

    #[test]
    fn jitter_never_reorders() {
        let mut l = DelayLine::new(ms(10));
        let t0 = Instant::now();
        let mut got = vec![];
        // message 0 gets 8 ms, message 1 (1 ms later) only 2 ms: it must wait for 0
        l.admit(0, verdict(false, 8, false), t0, &mut |m| got.push(m));
        let due1 = l.admit(1, verdict(false, 2, false), t0 + ms(1), &mut |m| {
            got.push(m)
        });
        assert_eq!(due1, Some(t0 + ms(8)));
        l.release_due(t0 + ms(5), &mut |m| got.push(m));
        assert!(got.is_empty());
        l.release_due(t0 + ms(8), &mut |m| got.push(m));
        assert_eq!(got, vec![0, 1]);
    }

    #[test]
    fn reorder_swaps_neighbours() {
        let mut l = DelayLine::new(ms(50));
        let t0 = Instant::now();
        let mut got = vec![];
        let mut out = |m| got.push(m);
        l.admit(0, verdict(false, 0, false), t0, &mut out);
        assert!(l.admit(1, verdict(false, 0, true), t0, &mut out).is_some());
        l.admit(2, verdict(false, 0, false), t0 + ms(1), &mut out);
        l.admit(3, verdict(false, 0, true), t0 + ms(2), &mut out);
        // a lost message does not release the held one
        l.admit(4, verdict(true, 0, false), t0 + ms(3), &mut out);
        l.admit(5, verdict(false, 0, false), t0 + ms(4), &mut out);
        assert_eq!(got, vec![0, 2, 1, 5, 3]);
        let c = l.counts();
        assert_eq!(
            (c.reordered, c.reorder_timeouts, c.dropped, c.delivered),
            (2, 0, 1, 5)
        );
    }

    #[test]
    fn reorder_with_delay_goes_after_the_successor() {
        let mut l = DelayLine::new(ms(15));
        let t0 = Instant::now();
        let mut got = vec![];
        l.admit(0, verdict(false, 5, true), t0, &mut |m| got.push(m));
        l.admit(1, verdict(false, 5, false), t0 + ms(1), &mut |m| {
            got.push(m)
        });
        l.release_due(t0 + ms(5), &mut |m| got.push(m));
        assert!(got.is_empty(), "0 is held until 1 is due at 6 ms");
        l.release_due(t0 + ms(6), &mut |m| got.push(m));
        assert_eq!(got, vec![1, 0]);
    }

    #[test]
    fn a_held_message_is_released_by_the_hold_bound() {
        let mut l = DelayLine::new(ms(20));
        let t0 = Instant::now();
        let mut got = vec![];
        let due = l.admit(7, verdict(false, 5, true), t0, &mut |m| got.push(m));
        assert_eq!(due, Some(t0 + ms(20)));
        assert_eq!(
            l.release_due(t0 + ms(19), &mut |m| got.push(m)),
            Some(t0 + ms(20))
        );
        assert!(got.is_empty());
        assert_eq!(l.release_due(t0 + ms(20), &mut |m| got.push(m)), None);
        assert_eq!(got, vec![7]);
        assert_eq!(l.counts().reorder_timeouts, 1);
        // a later message is not released before the held one was
        let d = l.admit(8, verdict(false, 1, false), t0 + ms(10), &mut |m| {
            got.push(m)
        });
        assert_eq!(d, Some(t0 + ms(20)));
    }

    #[test]
    fn counts_match_a_long_random_schedule() {
        // every admitted message is delivered exactly once, in an order that differs from arrival only
        // by the swaps counted
        let spec = LinkFaultSpec {
            loss: 0.05,
            delay: ms(5),
            jitter: ms(1),
            reorder: 0.05,
            hold: ms(16),
            retransmit: None,
        };
        let mut d = Decider::new(spec, 42);
        let mut l = DelayLine::new(spec.hold);
        let t0 = Instant::now();
        let mut got: Vec<u32> = vec![];
        for i in 0..20_000u32 {
            let now = t0 + Duration::from_micros(1000 * i as u64);
            l.release_due(now, &mut |m| got.push(m));
            l.admit(i, d.decide(), now, &mut |m| got.push(m));
        }
        l.release_due(t0 + Duration::from_secs(3600), &mut |m| got.push(m));
        let c = l.counts();
        assert_eq!(c.received, 20_000);
        assert_eq!(c.delivered + c.dropped, c.received);
        assert_eq!(got.len() as u64, c.delivered);
        let mut sorted = got.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), got.len(), "no duplicates");
        let inversions = got.windows(2).filter(|w| w[0] > w[1]).count() as u64;
        assert!(inversions <= c.reordered, "{inversions} > {}", c.reordered);
        assert!(inversions >= c.reordered - c.reorder_timeouts - 1);
        assert!((c.dropped as f64 / 20_000.0 - 0.05).abs() < 0.01);
        assert!((c.reordered as f64 / c.received as f64 - 0.05 * 0.95).abs() < 0.012);
    }

    #[test]
    fn retransmit_turns_loss_into_a_late_in_order_delivery() {
        let spec = LinkFaultSpec {
            loss: 0.3,
            delay: ms(5),
            retransmit: Some(ms(100)),
            reorder: 0.5,
            ..Default::default()
        };
        let mut d = Decider::new(spec, 9);
        let mut l = DelayLine::new(spec.hold);
        let t0 = Instant::now();
        let mut got: Vec<(u32, Instant)> = vec![];
        let n = 2000u32;
        for i in 0..n {
            let now = t0 + ms(i as u64);
            l.release_due(now, &mut |m| got.push((m, now)));
            let v = d.decide();
            assert!(!v.lost);
            if v.retransmitted {
                assert_eq!(v.delay, ms(105));
                assert!(!v.reorder, "a resent message is not also swapped");
            }
            l.admit(i, v, now, &mut |m| got.push((m, now)));
        }
        let end = t0 + Duration::from_secs(10);
        l.release_due(end, &mut |m| got.push((m, end)));
        let c = l.counts();
        assert_eq!((c.dropped, c.delivered), (0, n as u64));
        assert!(
            (c.retransmitted as f64 / n as f64 - 0.3).abs() < 0.05,
            "{c:?}"
        );
        // nothing overtakes a resent message
        let idx: Vec<u32> = got.iter().map(|x| x.0).collect();
        let inversions = idx.windows(2).filter(|w| w[0] > w[1]).count() as u64;
        assert_eq!(inversions, c.reordered - c.reorder_timeouts);
        // the message after a resent one waits for it (head-of-line)
        let mut d2 = Decider::new(spec, 9);
        let first_resent = (0..n).find(|_| d2.decide().retransmitted).unwrap();
        let pos = got.iter().position(|x| x.0 == first_resent).unwrap();
        let t_resent = got[pos].1;
        assert!(t_resent >= t0 + ms(first_resent as u64 + 105));
        assert!(got[pos + 1..].iter().all(|x| x.1 >= t_resent));
        assert!(
            LinkFaultConfig::parse("/team/status:loss=0.05,retransmit=100ms")
                .unwrap()
                .rules[0]
                .spec
                .retransmit
                .is_some_and(|r| r == ms(100))
        );
    }

    #[test]
    fn json_report_is_parseable() {
        let cfg = LinkFaultConfig::parse("/object/*:loss=0.05,delay=5ms").unwrap();
        let r = LineReport {
            topic: "/object/desired_twist".into(),
            node: "/arm1/arm".into(),
            pattern: "/object/*".into(),
            counts: LinkCounts {
                received: 100,
                dropped: 5,
                retransmitted: 0,
                delayed: 95,
                reordered: 0,
                reorder_timeouts: 0,
                delivered: 94,
            },
            pending: 1,
        };
        let v: serde_json::Value =
            serde_json::from_str(&reports_json(&cfg, std::slice::from_ref(&r))).unwrap();
        assert_eq!(v["lines"][0]["dropped"], 5);
        assert_eq!(v["lines"][0]["node"], "/arm1/arm");
        assert_eq!(v["rules"][0]["delay_s"], 0.005);
        assert!(summary_line(&r).contains("dropped 5 (5.00 %)"));
    }
}

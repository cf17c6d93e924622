//! Link faults: loss, delay, jitter and reordering injected where a message crosses a link.
//!
//! A link is the DDS boundary: a message between two nodes of one container is handed over in
//! memory and never crosses one, so faults apply only to what a container's subscriptions take
//! from DDS (`DdsFanout::fan_out` in `pubsub/fanout.rs`, on the pump thread), after rustdds
//! delivered it. To the node a lost message is lost for good, as a UDP datagram on the paper's
//! wireless link: reliable QoS has already acknowledged it, so DDS does not resend it (in
//! lockstep the suite's own resend of a step covers it; in realtime the receiver holds its last
//! input).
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
//!
//! # Files
//!
//! - `config.rs`: the rules: [`LinkFaultConfig::parse`] / [`LinkFaultConfig::from_env`], the
//!   topic globs ([`glob_match`]), durations and probabilities.
//! - `decider.rs`: each message's fate ([`Decider`], [`Verdict`]) from a seeded stream
//!   ([`SplitMix64`], [`stream_seed`]).
//! - `delay_line.rs`: one subscription's schedule and counts ([`DelayLine`], [`LinkCounts`]).
//! - `line.rs`: a faulty subscription: decider and delay line in front of its queue.
//! - `timer.rs`: a container's link faults and their timer thread, which releases what is due.
//! - `report.rs`: the counts at close ([`LineReport`], [`summary_line`], [`reports_json`]).

mod config;
mod decider;
mod delay_line;
mod line;
mod report;
mod timer;

pub use config::{
    glob_match, parse_duration, parse_probability, LinkFaultConfig, LinkFaultError, LinkFaultRule,
    LinkFaultSpec,
};
pub use decider::{stream_seed, Decider, SplitMix64, Verdict};
pub use delay_line::{DelayLine, LinkCounts};
pub use report::{reports_json, summary_line, LineReport};

pub(crate) use line::FaultLine;
pub(crate) use timer::LinkFaults;

/// Environment variable holding the rules.
pub const ENV_RULES: &str = "COOP_LINK_FAULTS";
/// Environment variable holding the seed (a `seed=` entry of the rules wins).
pub const ENV_SEED: &str = "COOP_LINK_FAULTS_SEED";
/// Environment variable naming a directory for the JSON counts.
pub const ENV_REPORT: &str = "COOP_LINK_FAULTS_REPORT";

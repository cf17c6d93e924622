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
//!
//! The two sides, one file each: `echo.rs`, the echo (the peer that answers: [`echo_main`], and the
//! pinger's handle on its child process and line protocol); `measure.rs`, the measuring side (the
//! pinger: discovery, pacing, the latency and per-thread statistics, the JSON report of [`run`]). This file
//! holds what both share: the options, the clock and stamps, the payloads.

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_runtime::{Container, ContainerOptions, Message, RosArgs};
use serde_json::{json, Value};

use crate::errors::BenchError;

mod echo;
mod measure;

pub use echo::echo_main;
pub use measure::{latency_stats, parse_schedstat, run, threads_of, ThreadCounters};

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_round_trip_the_monotonic_clock() {
        let a = mono_ns();
        let t = stamp_now();
        let b = mono_ns();
        let s = stamp_ns(&t);
        assert!(a <= s && s <= b);
    }
}

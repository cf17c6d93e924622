//! # coop_bench: the suite benchmark (issue 7)
//!
//! Runs the node suite as a user does (`launch_scripts/team.sh`, real processes over DDS on loopback) and
//! measures it from outside:
//!
//! - lockstep throughput (simulated s per wall s) of the paper's team in each deployment shape (process, robot,
//!   team);
//! - realtime at 1 kHz per shape: share of cycles whose every reference arrived before the next step, late
//!   and missed cycles, the sensor-to-reference latency per arm (the sim bridge's histogram: publication of
//!   step k's sensors to the arrival of arm i's reference for step k);
//! - scaling: generated teams of 2, 4, 8, 16 arms ([`gen_team`]) in lockstep, throughput and CPU per arm,
//!   internal forces (the world must settle, not just run);
//! - per process: CPU (utime + stime of /proc/<pid>/stat over the stepping window) and peak RSS (VmHWM).
//!
//! - [`hop`] (`coop-bench hop`): one DDS hop between two containers of this host with the suite's runtime:
//!   round-trip latency, CPU and thread wake-ups per message.
//!
//! Results: JSON (`results.json`, schema [`report::SCHEMA`], checked by [`report::validate`]) and a table
//! ([`report::table`]). `coop-bench run --quick` is the CI variant (short runs), the full mode runs every
//! lockstep case for >= 10 simulated s and every realtime case for >= 20 s.

pub mod cases;
pub mod errors;
pub mod gen_team;
pub mod hop;
pub mod procstat;
pub mod report;

pub use errors::BenchError;

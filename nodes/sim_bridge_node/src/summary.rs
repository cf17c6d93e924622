//! What a run did, for tests and tools: a JSON summary at exit (`summary_file`) and a CSV trace of the
//! object and platform poses (`trace_file`). Hashes are FNV-1a 64 over the IEEE-754 bits of the values, so
//! two runs with bit-identical results have identical hashes.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use coop_world::{JointReference, World};

use crate::errors::NodeError;
use crate::oracle::TrueInternalForces;

/// FNV-1a 64 over the bits of `xs`, continuing from `h`.
pub fn fnv1a(mut h: u64, xs: &[f64]) -> u64 {
    for x in xs {
        for b in x.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

/// FNV-1a offset basis.
pub const FNV_INIT: u64 = 0xcbf2_9ce4_8422_2325;

/// Sub-buckets per power of two of [`LatencyHistogram`] (2^7 = 128: relative bucket width < 0.8 %).
const HIST_SUB_BITS: u32 = 7;
const HIST_SUB: u64 = 1 << HIST_SUB_BITS;
/// Values up to 2^40 ns (~18 min) have their own bucket; larger ones go to the last.
const HIST_MAX_EXP: u32 = 40;
/// Number of buckets of [`LatencyHistogram`].
pub const HIST_BUCKETS: usize =
    (HIST_SUB + (HIST_MAX_EXP - HIST_SUB_BITS + 1) as u64 * HIST_SUB) as usize;

/// Fixed-size log-linear histogram of durations in nanoseconds (HDR-histogram style): values below 128 ns
/// exactly, above that 128 buckets per power of two. Recording is O(1) and never allocates (the buckets are
/// allocated once in [`LatencyHistogram::new`]); the exact minimum, maximum and sum are kept beside.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyHistogram {
    counts: Vec<u64>,
    pub count: u64,
    pub sum_ns: u128,
    pub min_ns: u64,
    pub max_ns: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self::new()
    }
}

impl LatencyHistogram {
    pub fn new() -> LatencyHistogram {
        LatencyHistogram {
            counts: vec![0; HIST_BUCKETS],
            count: 0,
            sum_ns: 0,
            min_ns: u64::MAX,
            max_ns: 0,
        }
    }

    /// Bucket of a value.
    pub fn bucket(v: u64) -> usize {
        if v < HIST_SUB {
            return v as usize;
        }
        let e = (63 - v.leading_zeros()).min(HIST_MAX_EXP);
        if e == HIST_MAX_EXP && v >> HIST_MAX_EXP > 1 {
            return HIST_BUCKETS - 1;
        }
        let sub = (v >> (e - HIST_SUB_BITS)) & (HIST_SUB - 1);
        (HIST_SUB + (e - HIST_SUB_BITS) as u64 * HIST_SUB + sub) as usize
    }

    /// Smallest value of bucket `b` and the bucket's width.
    pub fn bucket_range(b: usize) -> (u64, u64) {
        let b = b as u64;
        if b < HIST_SUB {
            return (b, 1);
        }
        let e = (b - HIST_SUB) / HIST_SUB + HIST_SUB_BITS as u64;
        let sub = (b - HIST_SUB) % HIST_SUB;
        let width = 1u64 << (e - HIST_SUB_BITS as u64);
        ((HIST_SUB + sub) * width, width)
    }

    /// Records one duration (ns). No allocation.
    pub fn record(&mut self, v: u64) {
        self.counts[Self::bucket(v)] += 1;
        self.count += 1;
        self.sum_ns += v as u128;
        self.min_ns = self.min_ns.min(v);
        self.max_ns = self.max_ns.max(v);
    }

    /// The value at quantile `q` (0..=1): the middle of the bucket holding the ceil(q n)-th smallest value,
    /// clamped to the exact [min, max]; the exact maximum for the last rank. None when empty.
    pub fn quantile(&self, q: f64) -> Option<u64> {
        if self.count == 0 {
            return None;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        if rank >= self.count {
            return Some(self.max_ns);
        }
        let mut seen = 0;
        for (b, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                let (lo, w) = Self::bucket_range(b);
                return Some((lo + w / 2).clamp(self.min_ns, self.max_ns));
            }
        }
        Some(self.max_ns)
    }

    /// Summary as JSON, microseconds: count, mean, median, p99, p99.9, max (null when empty).
    pub fn to_json(&self) -> serde_json::Value {
        let us = |v: Option<u64>| v.map(|x| x as f64 * 1e-3);
        serde_json::json!({
            "count": self.count,
            "mean_us": if self.count > 0 { Some(self.sum_ns as f64 / self.count as f64 * 1e-3) } else { None },
            "min_us": us((self.count > 0).then_some(self.min_ns)),
            "median_us": us(self.quantile(0.5)),
            "p99_us": us(self.quantile(0.99)),
            "p999_us": us(self.quantile(0.999)),
            "max_us": us((self.count > 0).then_some(self.max_ns)),
        })
    }
}

/// Steps whose publish time [`LatencyRecorder`] remembers (a reference older than this is not timed).
pub const LATENCY_RING: usize = 64;

/// Nanoseconds since the first call in this process (monotonic).
pub fn monotonic_ns() -> u64 {
    static BASE: OnceLock<Instant> = OnceLock::new();
    BASE.get_or_init(Instant::now).elapsed().as_nanos() as u64
}

/// Sensor-to-reference latency per arm: the time from the first publication of step k's sensor outputs to
/// the arrival (at the sim bridge) of arm i's joint reference for step k. First arrival per arm and step only
/// (republished duplicates are not timed). Fixed-size, no allocation per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LatencyRecorder {
    /// (step, publish time ns) ring, indexed by step % LATENCY_RING.
    published: Vec<(u64, u64)>,
    /// Last step timed per arm (+1; 0 = none).
    last: Vec<u64>,
    pub per_arm: Vec<LatencyHistogram>,
}

impl LatencyRecorder {
    pub fn new(arms: usize) -> LatencyRecorder {
        LatencyRecorder {
            published: vec![(u64::MAX, 0); LATENCY_RING],
            last: vec![0; arms],
            per_arm: (0..arms).map(|_| LatencyHistogram::new()).collect(),
        }
    }

    /// Step `k`'s sensors were published now (first send).
    pub fn published(&mut self, k: u64) {
        self.published_at(k, monotonic_ns());
    }

    pub fn published_at(&mut self, k: u64, t_ns: u64) {
        if self.published.is_empty() {
            return;
        }
        let n = self.published.len();
        self.published[(k % n as u64) as usize] = (k, t_ns);
    }

    /// Arm `i`'s reference for step `step` (a message stamp's step, may be negative) arrived now.
    pub fn arrived(&mut self, i: usize, step: i64) {
        self.arrived_at(i, step, monotonic_ns());
    }

    pub fn arrived_at(&mut self, i: usize, step: i64, t_ns: u64) {
        if step < 0 || i >= self.per_arm.len() || self.published.is_empty() {
            return;
        }
        let k = step as u64;
        if k < self.last[i] {
            return; // a duplicate or an older step
        }
        let (ks, tp) = self.published[(k % self.published.len() as u64) as usize];
        if ks != k {
            return; // too old (or from the future): not timed
        }
        self.last[i] = k + 1;
        self.per_arm[i].record(t_ns.saturating_sub(tp));
    }
}

/// Loop timing of a realtime run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RealtimeStats {
    /// World steps taken.
    pub steps: u64,
    /// Steps at which every arm's reference of that step had arrived.
    pub on_time_steps: u64,
    /// References (per arm and step) that were there in time / not.
    pub on_time_refs: u64,
    pub late_refs: u64,
    /// References used one step late (reference of step k-1 at step k).
    pub one_step_late_refs: u64,
    /// Sum of the ages (steps) of the references used, for the mean age.
    pub reference_age_sum: u64,
    /// Steps that started more than one Ts after their deadline.
    pub overruns: u64,
    /// Largest lateness of a step start, us.
    pub max_lateness_us: f64,
}

/// The run summary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    pub arms: Vec<String>,
    /// Steps taken (the world is at step `steps`).
    pub steps: u64,
    /// Step of the trajectory start t_s.
    pub start_step: u64,
    /// Wall time from the first completed step to the last, s.
    pub wall_time: f64,
    /// CPU time of this process over the same window, every thread (CLOCK_PROCESS_CPUTIME_ID), s: in the
    /// team shape, where one process holds every node, the team's CPU time.
    pub process_cpu_time: f64,
    /// Lockstep resends.
    pub resends: u64,
    /// Inputs refused (wrong lengths, names).
    pub bad_inputs: u64,
    pub stop_reason: String,
    /// The safe stop, if any (safety::FaultRecord as JSON; null when never stopped by a fault).
    pub fault: serde_json::Value,
    pub realtime: RealtimeStats,
    /// Hash of the joint references of the last step.
    pub last_reference_hash: u64,
    /// Last joint references (positions), per arm.
    pub last_reference_positions: Vec<Vec<f64>>,
    /// Object pose at the end: x y z qw qx qy qz.
    pub final_object_pose: [f64; 7],
    /// Hash of the final world state (object pose and twist, every arm's q and qdot, platform poses).
    pub state_hash: u64,
    /// Platform poses (x, y, phi) at the end.
    pub final_platform_poses: Vec<[f64; 3]>,
    /// Sensor-to-reference latency per arm (both modes).
    pub latency: LatencyRecorder,
    /// Internal forces of the true grasp wrenches, every published step.
    pub internal: TrueInternalForces,
}

impl Summary {
    pub fn new(arms: &[String]) -> Summary {
        Summary {
            arms: arms.to_vec(),
            latency: LatencyRecorder::new(arms.len()),
            ..Default::default()
        }
    }

    /// Records the references that took the world to step `k` (hash; allocation free after the first).
    pub fn record_step(&mut self, k: u64, refs: &[JointReference]) {
        self.steps = k;
        let mut h = FNV_INIT;
        if self.last_reference_positions.len() != refs.len() {
            self.last_reference_positions = vec![vec![]; refs.len()];
        }
        for (dst, r) in self.last_reference_positions.iter_mut().zip(refs) {
            h = fnv1a(h, &r.positions);
            h = fnv1a(h, &r.velocities);
            h = fnv1a(h, &r.accelerations);
            dst.clone_from(&r.positions);
        }
        self.last_reference_hash = h;
    }

    /// Final state of the world.
    pub fn finish(&mut self, world: &World) {
        let p = world.object_pose();
        let t = p.translation.vector;
        let q = p.rotation;
        self.final_object_pose = [t.x, t.y, t.z, q.w, q.i, q.j, q.k];
        let mut h = fnv1a(FNV_INIT, &self.final_object_pose);
        h = fnv1a(h, world.object_twist().as_slice());
        for i in 0..world.num_arms() {
            h = fnv1a(h, world.true_joint_positions(i));
            h = fnv1a(h, world.joint_velocities(i));
        }
        self.final_platform_poses.clear();
        for k in 0..world.num_platforms() {
            let pp = world.platform_pose(k);
            h = fnv1a(h, pp.as_slice());
            self.final_platform_poses.push([pp.x, pp.y, pp.z]);
        }
        self.state_hash = h;
    }

    /// Simulated seconds per wall second over the timed part of the run.
    pub fn speed(&self, ts: f64) -> f64 {
        if self.wall_time > 0.0 {
            self.steps.saturating_sub(1) as f64 * ts / self.wall_time
        } else {
            0.0
        }
    }

    /// As JSON.
    pub fn to_json(&self, ts: f64) -> serde_json::Value {
        let rt = &self.realtime;
        serde_json::json!({
            "arms": self.arms,
            "ts": ts,
            "steps": self.steps,
            "sim_time": self.steps as f64 * ts,
            "start_step": self.start_step,
            "start_time": self.start_step as f64 * ts,
            "wall_time": self.wall_time,
            "process_cpu_time": self.process_cpu_time,
            "speed": self.speed(ts),
            "resends": self.resends,
            "bad_inputs": self.bad_inputs,
            "stop_reason": self.stop_reason,
            "fault": self.fault,
            "last_reference_hash": format!("{:016x}", self.last_reference_hash),
            "last_reference_positions": self.last_reference_positions,
            "final_object_pose": self.final_object_pose,
            "final_platform_poses": self.final_platform_poses,
            "state_hash": format!("{:016x}", self.state_hash),
            "realtime": {
                "steps": rt.steps,
                "on_time_steps": rt.on_time_steps,
                "on_time_share": if rt.steps > 0 { rt.on_time_steps as f64 / rt.steps as f64 } else { 0.0 },
                "on_time_refs": rt.on_time_refs,
                "late_refs": rt.late_refs,
                "one_step_late_refs": rt.one_step_late_refs,
                "mean_reference_age_steps": if rt.steps > 0 { rt.reference_age_sum as f64 / (rt.on_time_refs + rt.late_refs).max(1) as f64 } else { 0.0 },
                "overruns": rt.overruns,
                "max_lateness_us": rt.max_lateness_us,
                "late_cycles": rt.steps - rt.on_time_steps,
                "missed_cycles": rt.overruns,
            },
            "internal_forces": self.internal.to_json(),
            "latency": self.arms.iter().zip(&self.latency.per_arm)
                .map(|(a, h)| (a.clone(), h.to_json()))
                .collect::<serde_json::Map<String, serde_json::Value>>(),
        })
    }

    /// Writes the JSON summary.
    pub fn write(&self, path: &Path, ts: f64) -> Result<(), NodeError> {
        let text = serde_json::to_string_pretty(&self.to_json(ts)).expect("json");
        std::fs::write(path, text + "\n").map_err(|e| NodeError::Output {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })
    }
}

/// CSV trace: `step,t,x,y,z,qw,qx,qy,qz` then `px,py,phi` per platform.
pub struct Tracer {
    file: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl Tracer {
    pub fn create(path: &Path, platforms: &[String]) -> Result<Tracer, NodeError> {
        let err = |e: std::io::Error| NodeError::Output {
            file: path.to_path_buf(),
            reason: e.to_string(),
        };
        let f = std::fs::File::create(path).map_err(err)?;
        let mut out = std::io::BufWriter::new(f);
        let mut head = String::from("step,t,x,y,z,qw,qx,qy,qz");
        for p in platforms {
            head.push_str(&format!(",{p}_x,{p}_y,{p}_phi"));
        }
        writeln!(out, "{head}").map_err(err)?;
        Ok(Tracer {
            file: path.to_path_buf(),
            out,
        })
    }

    /// One row for step `k` (full precision: `{:e}` round-trips f64).
    pub fn row(&mut self, k: u64, ts: f64, world: &World) -> Result<(), NodeError> {
        let p = world.object_pose();
        let t = p.translation.vector;
        let q = p.rotation;
        let r = (|| -> std::io::Result<()> {
            write!(
                self.out,
                "{k},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                k as f64 * ts,
                t.x,
                t.y,
                t.z,
                q.w,
                q.i,
                q.j,
                q.k
            )?;
            for kk in 0..world.num_platforms() {
                let pp = world.platform_pose(kk);
                write!(self.out, ",{:e},{:e},{:e}", pp.x, pp.y, pp.z)?;
            }
            writeln!(self.out)
        })();
        r.map_err(|e| NodeError::Output {
            file: self.file.clone(),
            reason: e.to_string(),
        })
    }

    pub fn flush(&mut self) -> Result<(), NodeError> {
        self.out.flush().map_err(|e| NodeError::Output {
            file: self.file.clone(),
            reason: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_distinguishes_bits() {
        let a = fnv1a(FNV_INIT, &[1.0, 2.0]);
        assert_eq!(a, fnv1a(FNV_INIT, &[1.0, 2.0]));
        assert_ne!(a, fnv1a(FNV_INIT, &[2.0, 1.0]));
        assert_ne!(fnv1a(FNV_INIT, &[0.0]), fnv1a(FNV_INIT, &[-0.0]));
        // Known FNV-1a 64 of the empty input is the offset basis.
        assert_eq!(fnv1a(FNV_INIT, &[]), 0xcbf29ce484222325);
    }

    #[test]
    fn record_step_hashes_the_references() {
        let mut s = Summary::new(&["a".into()]);
        let r = JointReference::hold(&[0.1, 0.2]);
        s.record_step(1, std::slice::from_ref(&r));
        let h1 = s.last_reference_hash;
        let mut r2 = r.clone();
        r2.velocities[1] = 1e-300;
        s.record_step(2, &[r2]);
        assert_ne!(h1, s.last_reference_hash);
        assert_eq!(s.steps, 2);
        assert_eq!(s.last_reference_positions, vec![vec![0.1, 0.2]]);
    }

    #[test]
    fn histogram_buckets_cover_values_contiguously() {
        // every bucket's range starts where the previous one ended, and a value lands in its own range
        let mut next = 0;
        for b in 0..HIST_BUCKETS - 1 {
            let (lo, w) = LatencyHistogram::bucket_range(b);
            assert_eq!(lo, next, "bucket {b}");
            assert_eq!(LatencyHistogram::bucket(lo), b);
            assert_eq!(LatencyHistogram::bucket(lo + w - 1), b);
            next = lo + w;
        }
        assert_eq!(LatencyHistogram::bucket(u64::MAX), HIST_BUCKETS - 1);
        // relative width below 1 % above 128 ns
        let (lo, w) = LatencyHistogram::bucket_range(LatencyHistogram::bucket(123_456));
        assert!(lo <= 123_456 && 123_456 < lo + w && (w as f64) / (lo as f64) < 0.01);
    }

    #[test]
    fn histogram_quantiles_match_sorted_values() {
        // 1..=10000 us: the exact quantiles are known; the histogram is within a bucket width (< 0.8 %)
        let mut h = LatencyHistogram::new();
        for v in (1..=10_000u64).rev() {
            h.record(v * 1000);
        }
        assert_eq!(h.count, 10_000);
        for (q, exact) in [
            (0.5, 5_000_000.0),
            (0.99, 9_900_000.0),
            (0.999, 9_990_000.0),
        ] {
            let got = h.quantile(q).unwrap() as f64;
            assert!(
                (got - exact).abs() / exact < 0.008,
                "q {q}: {got} vs {exact}"
            );
        }
        assert_eq!(h.quantile(1.0), Some(10_000_000));
        assert_eq!(h.max_ns, 10_000_000);
        assert_eq!(h.min_ns, 1000);
        let j = h.to_json();
        assert!((j["mean_us"].as_f64().unwrap() - 5000.5).abs() < 1e-9);
        assert!(LatencyHistogram::new().quantile(0.5).is_none());
        assert!(LatencyHistogram::new().to_json()["median_us"].is_null());
    }

    #[test]
    fn latency_recorder_times_first_arrivals_of_remembered_steps() {
        let mut r = LatencyRecorder::new(2);
        r.published_at(0, 1_000);
        r.published_at(1, 2_000);
        r.arrived_at(0, 0, 1_500); // 500 ns
        r.arrived_at(0, 0, 9_999); // duplicate: not timed
        r.arrived_at(1, 1, 2_300); // 300 ns
        r.arrived_at(1, 0, 2_400); // older than the last timed: not timed
        r.arrived_at(0, -1, 5_000); // before step 0: not timed
        r.arrived_at(0, 7, 5_000); // never published: not timed
        assert_eq!(r.per_arm[0].count, 1);
        assert_eq!(r.per_arm[0].max_ns, 500);
        assert_eq!(r.per_arm[1].count, 1);
        assert_eq!(r.per_arm[1].max_ns, 300);
        // a step LATENCY_RING later overwrites the slot: the old step is no longer timed
        r.published_at(LATENCY_RING as u64 + 1, 10_000);
        r.arrived_at(0, 1, 10_500);
        assert_eq!(r.per_arm[0].count, 1);
    }
}

//! What a run did, for tests and tools: a JSON summary at exit (`summary_file`) and a CSV trace of the
//! object and platform poses (`trace_file`). Hashes are FNV-1a 64 over the IEEE-754 bits of the values, so
//! two runs with bit-identical results have identical hashes.

use std::io::Write;
use std::path::{Path, PathBuf};

use coop_world::{JointReference, World};

use crate::errors::NodeError;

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
    /// Lockstep resends.
    pub resends: u64,
    /// Inputs refused (wrong lengths, names).
    pub bad_inputs: u64,
    pub stop_reason: String,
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
}

impl Summary {
    pub fn new(arms: &[String]) -> Summary {
        Summary {
            arms: arms.to_vec(),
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
            "speed": self.speed(ts),
            "resends": self.resends,
            "bad_inputs": self.bad_inputs,
            "stop_reason": self.stop_reason,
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
            },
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
}

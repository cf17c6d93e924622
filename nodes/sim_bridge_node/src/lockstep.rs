//! Lockstep stepping: step `k` is published and the world steps once every arm's `joint_reference(k)` and
//! every platform's `cmd_vel(k-1)` are in (step 0: and the supervisor says RUNNING); a step that misses an
//! input is resent after `resend_timeout`; a controlled stop whose step cannot complete holds.

use std::time::{Duration, Instant};

use coop_lockstep::status::DURATION_REACHED;
use coop_runtime::{log_info, log_throttle_wall, LogLevel};
use coop_world::JointReference;
use nalgebra::Vector3;

use crate::safety;
use crate::stop::Follow;
use crate::turn::Turn;
use crate::{NodeError, RefSlot, SimBridge, RING_DEPTH};
use coop_lockstep::{Offer, StepRing};

/// Lockstep: step `k` is published and waits for `joint_reference(k)` of every arm and `cmd_vel(k-1)` of
/// every platform.
pub(crate) struct Lockstep {
    pub(crate) refs: Vec<StepRing<RefSlot, RING_DEPTH>>,
    pub(crate) cmds: Vec<StepRing<Vector3<f64>, RING_DEPTH>>,
    pub(crate) step_refs: Vec<JointReference>,
    pub(crate) step_cmds: Vec<Vector3<f64>>,
    pub(crate) scratch: JointReference,
    pub(crate) k: u64,
    pub(crate) ks: Option<u64>,
    /// The step without a cmd_vel of its previous step: 0, and the step at which a resume happened.
    pub(crate) fresh_step: u64,
    /// Since when the team is stopped by a fault.
    pub(crate) stopped: Option<Instant>,
    /// Since when the controlled stop holds the references (the world no longer steps); the run ends
    /// `fault_hold_time` after it without a resume.
    pub(crate) held_at: Option<Instant>,
    pub(crate) last_send: Instant,
    /// When step k was first sent (the stale-stop clock).
    pub(crate) step_sent: Instant,
    pub(crate) wall_start: Option<Instant>,
    pub(crate) last_turn: Instant,
}

impl Lockstep {
    /// Bits (of the bridge's WaitSet) of the inputs step k still waits for; 0 when stopped.
    pub(crate) fn missing_mask(&self, ref_bits: &[u64], cmd_bits: &[u64]) -> u64 {
        if self.held_at.is_some() {
            return 0;
        }
        let mut mask = 0;
        for (r, b) in self.refs.iter().zip(ref_bits) {
            if !r.contains(self.k as i64) {
                mask |= b;
            }
        }
        if let Some(s) = self.cmd_step() {
            for (c, b) in self.cmds.iter().zip(cmd_bits) {
                if !c.contains(s as i64) {
                    mask |= b;
                }
            }
        }
        mask
    }

    /// The step whose cmd_vel step k waits for: k-1; none right after a resume; at step 0 cmd_vel(0)
    /// (used at step 1, but waited for here: step 0 is resent until every platform's cmd_vel path
    /// delivered once; a cmd_vel(0) lost while DDS was still matching would otherwise stall step 1
    /// for good, the coordinator answering only the step its arms are at).
    fn cmd_step(&self) -> Option<u64> {
        if self.k == 0 {
            Some(0)
        } else if self.k == self.fresh_step {
            None
        } else {
            Some(self.k - 1)
        }
    }

    fn complete(&self) -> bool {
        self.held_at.is_none()
            // the world leaves step 0 once the supervisor says RUNNING
            && (self.k > 0 || self.ks.is_some())
            && self.refs.iter().all(|r| r.contains(self.k as i64))
            && self
                .cmd_step()
                .is_none_or(|s| self.cmds.iter().all(|c| c.contains(s as i64)))
    }
}

impl SimBridge {
    /// Takes every queued input of the lockstep step rings; true if anything was received.
    fn lockstep_drain(&mut self, st: &mut Lockstep) -> bool {
        let mut any = false;
        for i in 0..self.sub_refs.len() {
            while let Some(m) = self.sub_refs[i].try_recv() {
                any = true;
                if let Some(step) = self.accept_reference(i, &m, None, &mut st.scratch) {
                    let scratch = &st.scratch;
                    let offer = st.refs[i].offer(step, st.k as i64, |slot| {
                        slot.r.positions.clone_from(&scratch.positions);
                        slot.r.velocities.clone_from(&scratch.velocities);
                        slot.r.accelerations.clone_from(&scratch.accelerations);
                    });
                    if offer == Offer::TooFar {
                        let topic = coop_graph::topics::joint_reference(&self.arms[i]);
                        self.refuse(
                            &topic,
                            "future step",
                            &format!("step {step} while at step {}", st.k),
                        );
                    }
                }
                self.sub_refs[i].recycle(m);
            }
        }
        for j in 0..self.sub_cmds.len() {
            while let Some(m) = self.sub_cmds[j].try_recv() {
                any = true;
                if let Some((step, v)) = self.cmd_of(j, &m) {
                    // cmd_vel(j) is used at step j + 1: offer it against the step it is waited for.
                    let _ = st.cmds[j].offer(step, st.k.saturating_sub(1) as i64, |slot| *slot = v);
                }
                self.sub_cmds[j].recycle(m);
            }
        }
        any |= self.drain_twist();
        while let Some(m) = self.sub_status.try_recv() {
            any = true;
            let k = st.k;
            if self.follow_status(&m, k, &mut st.ks, &mut st.stopped) == Follow::Resumed {
                st.held_at = None;
                st.fresh_step = k;
                st.step_sent = Instant::now();
            }
            self.sub_status.recycle(m);
        }
        any
    }

    /// The topics step k still waits for (for the log and the stale-stop reason).
    fn lockstep_missing(&self, st: &Lockstep) -> Vec<String> {
        let k = st.k;
        self.arms
            .iter()
            .zip(&st.refs)
            .filter(|(_, r)| !r.contains(k as i64))
            .map(|(a, _)| coop_graph::topics::joint_reference(a))
            .chain(
                self.platforms
                    .iter()
                    .zip(&st.cmds)
                    .filter(|(_, c)| st.cmd_step().is_some_and(|s| !c.contains(s as i64)))
                    .map(|(p, _)| coop_graph::topics::cmd_vel(p)),
            )
            .collect()
    }

    /// One lockstep turn.
    pub(crate) fn lockstep_turn(
        &mut self,
        st: &mut Lockstep,
        now: Instant,
    ) -> Result<Turn, NodeError> {
        if self.node.shutdown().is_triggered() {
            return self.end("shutdown requested".to_string());
        }
        self.maybe_periodic();
        let gap = now.saturating_duration_since(st.last_turn);
        if gap > safety::STALL + self.resend_timeout {
            // this process was not running: nobody can be blamed for that time
            st.step_sent = (st.step_sent + gap).min(now);
            self.fault.stalls += 1;
        }
        st.last_turn = now;
        let mut acted = self.lockstep_drain(st);
        if let Some(t) = st.held_at {
            if now.saturating_duration_since(t) >= self.fault_hold_time {
                return self.end(format!("fault: {}", self.fault.reason));
            }
        }
        if st.complete() {
            return self.lockstep_step(st);
        }
        if st.stopped.is_some()
            && st.held_at.is_none()
            && now.saturating_duration_since(st.step_sent) >= self.stop_hold_after()
        {
            // a node went silent during the controlled stop: the step cannot complete, hold here
            log_info!(
                self.node.logger(),
                "controlled stop: step {} incomplete for {:.3} s: every arm holds its reference",
                st.k,
                now.saturating_duration_since(st.step_sent).as_secs_f64()
            );
            st.held_at = Some(now);
            self.fault.hold_step = Some(st.k);
            acted = true;
        }
        let mut missing = None;
        if now >= st.last_send + self.resend_timeout {
            let k = st.k;
            let with_tf = self.tf_every > 0 && k.is_multiple_of(self.tf_every);
            self.publish_cached(with_tf)?;
            self.outputs.summary.resends += 1;
            if st.stopped.is_none() {
                let missing = missing.get_or_insert_with(|| self.lockstep_missing(st));
                log_throttle_wall!(
                    self.node.logger(),
                    LogLevel::Info,
                    Duration::from_secs(2),
                    "step {k}: resent outputs; waiting for {missing:?}"
                );
            }
            st.last_send = now;
            acted = true;
        }
        if acted {
            return Ok(Turn::Busy);
        }
        let mut until = (st.last_send + self.resend_timeout).min(self.next_periodic());
        match (st.stopped, st.held_at) {
            (_, Some(t)) => until = until.min(t + self.fault_hold_time),
            (Some(_), None) => until = until.min(st.step_sent + self.stop_hold_after()),
            (None, _) => {}
        }
        Ok(Turn::Idle { until: Some(until) })
    }

    /// Steps the world with the complete inputs of step k and publishes step k+1.
    fn lockstep_step(&mut self, st: &mut Lockstep) -> Result<Turn, NodeError> {
        let k = st.k;
        for (dst, r) in st.step_refs.iter_mut().zip(&st.refs) {
            let src = &r.get_ref(k as i64).expect("complete").r;
            dst.positions.clone_from(&src.positions);
            dst.velocities.clone_from(&src.velocities);
            dst.accelerations.clone_from(&src.accelerations);
        }
        for (dst, c) in st.step_cmds.iter_mut().zip(&st.cmds) {
            *dst = if k == st.fresh_step {
                Vector3::zeros()
            } else {
                *c.get_ref((k - 1) as i64).expect("complete")
            };
        }
        self.step_world(k, &st.step_refs, &st.step_cmds)?;
        let k = k + 1;
        st.k = k;
        if k == 1 {
            st.wall_start = Some(Instant::now());
            self.cpu_at_wall_start = Some(coop_runtime::cpu_time::process_cpu_seconds());
        }
        if let Some(w) = st.wall_start {
            self.outputs.summary.wall_time = w.elapsed().as_secs_f64();
        }
        if st.stopped.is_some() && st.held_at.is_none() && self.ready_to_hold(k) {
            st.held_at = Some(Instant::now());
        }
        if self.duration_reached(k, st.ks) && st.stopped.is_none() {
            return self.end(DURATION_REACHED.to_string());
        }
        // one progress line per simulated second (not per step: logging formats)
        let per_second = (1.0 / self.ts).round() as u64;
        if per_second > 0 && k.is_multiple_of(per_second) {
            let wall = self.outputs.summary.wall_time;
            let sim = k as f64 * self.ts;
            log_info!(
                self.node.logger(),
                "progress: t = {sim:.0} s simulated, {:.2}x real time",
                if wall > 0.0 { sim / wall } else { 0.0 }
            );
        }
        self.publish_step(k)?;
        st.last_send = Instant::now();
        st.step_sent = st.last_send;
        Ok(Turn::Busy)
    }
}

//! Realtime stepping: the world steps on the wall clock at 1/Ts, holding each arm's last reference and each
//! platform's last cmd_vel (zero after the hardware's `cmd_vel_timeout`).

use std::time::{Duration, Instant};

use coop_lockstep::status::DURATION_REACHED;
use coop_world::JointReference;
use nalgebra::Vector3;

use crate::safety;
use crate::stop::Follow;
use crate::turn::Turn;
use crate::{NodeError, SimBridge};

/// Realtime: the world steps on the wall clock at 1/Ts, holding the last inputs.
pub(crate) struct Realtime {
    pub(crate) held: Vec<JointReference>,
    pub(crate) held_step: Vec<i64>,
    pub(crate) scratch: JointReference,
    pub(crate) held_cmd: Vec<Vector3<f64>>,
    pub(crate) cmd_step: Vec<i64>,
    /// When each platform's newest cmd_vel arrived (the hardware's command timeout).
    pub(crate) cmd_heard: Vec<Instant>,
    /// Held (after a controlled stop): the references frozen at the hold and zero platform velocity.
    pub(crate) frozen: Vec<JointReference>,
    pub(crate) zero_cmd: Vec<Vector3<f64>>,
    pub(crate) stopped: Option<Instant>,
    /// Since when the controlled stop holds the references (`frozen`, `zero_cmd`); the run ends
    /// `fault_hold_time` after it without a resume.
    pub(crate) held_at: Option<Instant>,
    pub(crate) k: u64,
    pub(crate) ks: Option<u64>,
    pub(crate) t0: Instant,
    pub(crate) ts: Duration,
    pub(crate) last_turn: Instant,
}

impl Realtime {
    /// Deadline of the tick that steps the world from k to k+1.
    fn deadline(&self) -> Instant {
        self.t0 + self.ts * (self.k as u32 + 1)
    }
}

impl SimBridge {
    /// Takes every queued input into the held references / cmd_vel; true if anything was received.
    fn realtime_drain(&mut self, st: &mut Realtime, now: Instant) -> bool {
        let mut any = false;
        for i in 0..self.sub_refs.len() {
            while let Some(m) = self.sub_refs[i].try_recv() {
                any = true;
                let held = Some(st.held_step[i]);
                if let Some(step) = self.accept_reference(i, &m, held, &mut st.scratch) {
                    std::mem::swap(&mut st.held[i], &mut st.scratch);
                    st.held_step[i] = step;
                }
                self.sub_refs[i].recycle(m);
            }
        }
        for j in 0..self.sub_cmds.len() {
            while let Some(m) = self.sub_cmds[j].try_recv() {
                any = true;
                if let Some((step, v)) = self.cmd_of(j, &m) {
                    if step >= st.cmd_step[j] {
                        st.cmd_step[j] = step;
                        st.held_cmd[j] = v;
                        st.cmd_heard[j] = now;
                    } else {
                        let topic = coop_graph::topics::cmd_vel(&self.platforms[j]);
                        self.refuse(
                            &topic,
                            "out-of-order",
                            &format!("step {step} after step {}", st.cmd_step[j]),
                        );
                    }
                }
                self.sub_cmds[j].recycle(m);
            }
        }
        any |= self.drain_twist();
        while let Some(m) = self.sub_status.try_recv() {
            any = true;
            let k = st.k;
            match self.follow_status(&m, k, &mut st.ks, &mut st.stopped) {
                Follow::Resumed => st.held_at = None,
                // stopped before the team moved: nothing to decelerate, hold at once
                Follow::Stopped if st.held_at.is_none() && st.ks.is_none() => {
                    for (dst, src) in st.frozen.iter_mut().zip(&st.held) {
                        dst.clone_from(src);
                    }
                    st.held_at = Some(now);
                    self.fault.hold_step = Some(k);
                }
                _ => {}
            }
            self.sub_status.recycle(m);
        }
        any
    }

    /// One realtime turn.
    pub(crate) fn realtime_turn(
        &mut self,
        st: &mut Realtime,
        now: Instant,
    ) -> Result<Turn, NodeError> {
        let received = self.realtime_drain(st, now);
        if self.node.shutdown().is_triggered() {
            return self.end("shutdown requested".to_string());
        }
        let deadline = st.deadline();
        if now < deadline {
            return Ok(if received {
                Turn::Busy
            } else {
                Turn::Idle {
                    until: Some(deadline),
                }
            });
        }
        self.maybe_periodic();
        let now = Instant::now();
        let gap = now.saturating_duration_since(st.last_turn);
        if gap > safety::STALL {
            self.fault.stalls += 1;
        }
        st.last_turn = now;
        let k = st.k;
        if let Some(t) = st.held_at {
            if now.saturating_duration_since(t) >= self.fault_hold_time {
                return self.end(format!("fault: {}", self.fault.reason));
            }
        }
        // the hardware's command timeout: a platform whose cmd_vel is older than cmd_vel_timeout stops
        for (j, heard) in st.cmd_heard.iter().enumerate() {
            if now.saturating_duration_since(*heard) > self.cmd_vel_timeout
                && st.held_cmd[j] != Vector3::zeros()
            {
                st.held_cmd[j] = Vector3::zeros();
                coop_runtime::log_warn!(
                    self.node.logger(),
                    "{}: no cmd_vel for {:.3} s (cmd_vel_timeout): the platform stops",
                    self.platforms[j],
                    now.saturating_duration_since(*heard).as_secs_f64()
                );
            }
        }
        let rt = &mut self.outputs.summary.realtime;
        rt.steps += 1;
        for &s in &st.held_step {
            if s == k as i64 {
                rt.on_time_refs += 1;
            } else {
                rt.late_refs += 1;
                if s + 1 == k as i64 {
                    rt.one_step_late_refs += 1;
                }
            }
            rt.reference_age_sum += (k as i64 - s).max(0) as u64;
        }
        if st.held_step.iter().all(|&s| s == k as i64) {
            rt.on_time_steps += 1;
        }
        let lateness = Instant::now().saturating_duration_since(deadline);
        if lateness > st.ts {
            rt.overruns += 1;
        }
        rt.max_lateness_us = rt.max_lateness_us.max(lateness.as_secs_f64() * 1e6);
        if st.stopped.is_some() {
            self.fault.held_steps += 1;
            // the controlled stop: every arm's impedance keeps running on its live references (a
            // silent arm's is its last) until the team is at rest; then the references are frozen
            if st.held_at.is_none() && self.ready_to_hold(k) {
                for (dst, src) in st.frozen.iter_mut().zip(&st.held) {
                    dst.clone_from(src);
                }
                st.held_at = Some(now);
            }
        }
        if st.held_at.is_some() {
            self.step_world(k, &st.frozen, &st.zero_cmd)?;
        } else {
            self.step_world(k, &st.held, &st.held_cmd)?;
        }
        let k = k + 1;
        st.k = k;
        self.outputs.summary.wall_time = st.t0.elapsed().as_secs_f64();
        if self.duration_reached(k, st.ks) && st.stopped.is_none() {
            return self.end(DURATION_REACHED.to_string());
        }
        self.publish_step(k)?;
        Ok(Turn::Busy)
    }
}

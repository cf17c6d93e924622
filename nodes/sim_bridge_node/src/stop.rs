//! The bridge's side of the safe stop ([`crate::safety`]): STOPPED with the reason and the faulty arms,
//! when the controlled stop may hold the references, and the reason text of a lockstep stale stop.

use std::time::{Duration, Instant};

use coop_msgs::msg::TeamStatus;
use coop_runtime::log_info;

use crate::safety;
use crate::SimBridge;

impl SimBridge {
    /// The safe stop: STOPPED with the reason, the faulty arms flagged; the loops then hold.
    pub(crate) fn safe_stop(
        &mut self,
        k: u64,
        reason: String,
        arms: &[usize],
        detect_wall: f64,
        detect_sim: f64,
    ) {
        for &i in arms {
            if let Some(f) = self.arm_fault.get_mut(i) {
                *f = true;
            }
        }
        if self.fault.reason.is_empty() {
            self.fault.reason = reason.clone();
            self.fault.step = k;
            self.fault.detect_wall_s = detect_wall;
            self.fault.detect_sim_s = detect_sim;
        }
        self.fault.faulty_arms = self
            .arms
            .iter()
            .zip(&self.arm_fault)
            .filter(|(_, f)| **f)
            .map(|(a, _)| a.clone())
            .collect();
        self.monitor.mark_stop();
        let text = format!(
            "fault: {reason}; controlled stop: the object decelerates to rest, then every arm holds; send {} to resume",
            safety::TEAM_RESUME
        );
        coop_runtime::log_error!(
            self.node.logger(),
            "STOPPED at step {k} (t = {:.3} s): {text}",
            k as f64 * self.ts
        );
        self.publish_status(TeamStatus::STOPPED, &text, k, k);
        // a resume sent before the fault does not count
        while self.sub_resume.try_recv().is_some() {}
    }

    /// Whether a controlled stop that began at the fault's step may hold the references at step `k`:
    /// the desired object twist is zero and every platform is at rest, or [`safety::MAX_STOP_TIME`]
    /// has passed. Records the hold step.
    pub(crate) fn ready_to_hold(&mut self, k: u64) -> bool {
        let at_rest = self.desired_at_rest
            && (0..self.world.num_platforms()).all(|j| {
                let v = self.world.platform_velocity(j);
                v.xy().norm() < safety::REST_LINEAR_SPEED && v.z.abs() < safety::REST_ANGULAR_SPEED
            });
        let late = (k.saturating_sub(self.fault.step)) as f64 * self.ts >= safety::MAX_STOP_TIME;
        if at_rest || late {
            self.fault.hold_step = Some(k);
            log_info!(
                self.node.logger(),
                "controlled stop: {} at step {k}, {:.3} s after the stop: every arm holds its reference",
                if at_rest { "at rest" } else { "not at rest (MAX_STOP_TIME)" },
                k.saturating_sub(self.fault.step) as f64 * self.ts
            );
        }
        at_rest || late
    }

    /// Reason of a stale stop in lockstep at step `k` (`waited` since the step was first sent).
    pub(crate) fn lockstep_stale_reason(
        &self,
        k: u64,
        waited: Duration,
        missing: &[String],
        now: Instant,
    ) -> (String, Vec<usize>, f64, f64) {
        let (text, kinds) = match self.watchdog.reason(now) {
            Some((t, kinds)) => (t, kinds),
            None => (String::new(), vec![]),
        };
        let silent_arms = safety::arms_of(&kinds);
        let (wall, sim) = self
            .watchdog
            .longest_silence(k, self.ts, now)
            .unwrap_or((waited.as_secs_f64(), 0.0));
        let reason = format!(
            "step {k} incomplete for {:.3} s (wall): waiting for {} {}",
            waited.as_secs_f64(),
            missing.join(", "),
            if text.is_empty() {
                String::new()
            } else {
                format!("; {text}")
            }
        );
        (reason, silent_arms, wall, sim)
    }
}

//! The bridge's side of the team status (the supervisor's, `coop_supervisor_node`): the hardware follows
//! it. RUNNING starts the run (lockstep: the world leaves step 0) or resumes a stop; STOPPED begins the
//! controlled stop (the world steps on with every arm's live reference until at rest, then holds); a
//! refused start ends the run; "duration reached" is the bridge's own end at the same step.

use std::time::Instant;

use coop_lockstep::status::{DURATION_REACHED, REFUSED};
use coop_msgs::msg::TeamStatus;
use coop_runtime::{log_error, log_info};

use crate::safety;
use crate::SimBridge;

/// What a team status means for the stepping.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Follow {
    Nothing,
    /// The first RUNNING: the trajectory starts at this step.
    Started(u64),
    /// A stop began (the controlled stop).
    Stopped,
    /// RUNNING after a stop: the references are live again.
    Resumed,
}

impl SimBridge {
    /// Follows one team status at step `k`: `ks` (the start step) and `stopped` (since when the team is
    /// stopped) are the stepping's; a refused start ends the run (`end_reason`).
    pub(crate) fn follow_status(
        &mut self,
        m: &TeamStatus,
        k: u64,
        ks: &mut Option<u64>,
        stopped: &mut Option<Instant>,
    ) -> Follow {
        self.state_text = match m.state {
            TeamStatus::WAITING => "WAITING".to_string(),
            TeamStatus::RUNNING => "RUNNING".to_string(),
            TeamStatus::HOLDING => "HOLDING".to_string(),
            _ => format!("STOPPED: {}", m.reason),
        };
        match m.state {
            TeamStatus::RUNNING if ks.is_none() => {
                let s = self.clock.step_of_time(&m.header.stamp).max(0) as u64;
                *ks = Some(s);
                self.outputs.summary.start_step = s;
                if let Some(spike) = self.outputs.spike.as_mut() {
                    spike.on_start(s, self.ts);
                    log_info!(
                        self.node.logger(),
                        "fault injection: a spike of {:?} N on {}'s measured force {:.3} s after t_s for {:.3} s",
                        spike.force,
                        self.arms[spike.arm],
                        spike.start,
                        spike.duration
                    );
                }
                log_info!(
                    self.node.logger(),
                    "RUNNING at step {k}: trajectory starts at t_s = {:.3} s",
                    s as f64 * self.ts
                );
                Follow::Started(s)
            }
            TeamStatus::RUNNING if stopped.is_some() => {
                *stopped = None;
                self.fault.resumes += 1;
                self.arm_fault.iter_mut().for_each(|f| *f = false);
                self.outputs.summary.internal.reset_latest();
                log_info!(
                    self.node.logger(),
                    "RUNNING: {} (the hardware at step {k})",
                    m.reason
                );
                Follow::Resumed
            }
            TeamStatus::STOPPED if m.reason == DURATION_REACHED => Follow::Nothing,
            TeamStatus::STOPPED if m.reason.starts_with(REFUSED) => {
                log_error!(self.node.logger(), "{}", m.reason);
                self.end_reason = Some(m.reason.clone());
                Follow::Nothing
            }
            TeamStatus::STOPPED if stopped.is_none() => {
                self.record_stop(k, &m.reason, &m.arm_fault);
                *stopped = Some(Instant::now());
                Follow::Stopped
            }
            _ => Follow::Nothing,
        }
    }

    /// The stop at step `k`: the fault record (reason, step, the flagged arms), the forces at the stop.
    fn record_stop(&mut self, k: u64, reason: &str, arm_fault: &[bool]) {
        for (f, &flag) in self.arm_fault.iter_mut().zip(arm_fault) {
            *f |= flag;
        }
        if self.fault.reason.is_empty() {
            self.fault.reason = reason.to_string();
            self.fault.step = k;
        }
        self.fault.faulty_arms = self
            .arms
            .iter()
            .zip(&self.arm_fault)
            .filter(|(_, f)| **f)
            .map(|(a, _)| a.clone())
            .collect();
        self.outputs.summary.internal.mark_stop();
        log_error!(
            self.node.logger(),
            "STOPPED at step {k} (t = {:.3} s): {reason}; the world steps on with every arm's live reference until the team is at rest, then holds",
            k as f64 * self.ts
        );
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
}

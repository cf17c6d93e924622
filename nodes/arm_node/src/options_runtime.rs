//! The issue-9 options at run time ([`OptionsRuntime`]): their `/object/internal_wrench` subscription and
//! `/{arm}/grasp_estimate` publisher, the team input of each step ([`TeamInput`]: lockstep waits for
//! `internal_wrench(k-1)` up to [`TEAM_INPUT_PATIENCE`]) and the options' step after `arm_step(k)`. What the
//! options compute and why is `crate::options` (module doc: data path, per step, common mode).
//!
//! # Allocation
//! The `/object/internal_wrench` messages go back to their pool after [`OptionsRuntime::on_internal_wrench`]
//! ([`OptionsRuntime::recycle`]) and the estimate is published from a kept message: the options' turn
//! allocates nothing (tests/alloc_step.rs, domain 37).

use coop_control::grasp::GraspGeometry;
use coop_control::grasp_estimation::EstimatorPhase;
use coop_graph::{frames, topics};
use coop_msgs::geometry_msgs::{Point, Quaternion as QuatMsg};
use coop_msgs::msg::{GraspEstimate, InternalWrenchArray};
use coop_msgs::std_msgs::Header;
use coop_runtime::{never, qos, NodeHandle, Publisher, Receiver, Subscription};
use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};

use crate::options::{Options, OptionsState};
use crate::params::{Params, Tunables};
use crate::topics::own_topic;
use crate::NodeError;
use coop_lockstep::{StepClock, StepRing};

/// Wall time the lockstep loop waits for `internal_wrench(k-1)` once everything else of step `k` is in.
pub const TEAM_INPUT_PATIENCE: std::time::Duration = std::time::Duration::from_millis(50);

/// Whether step `k` can be computed as far as the team input is concerned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TeamInput {
    /// Not needed (no option uses it) or the first step (no previous step): zero object wrench.
    None,
    /// The net object wrench of step `k-1` (or the newest one after the patience ran out).
    Ready(Vector6<f64>),
    /// Lockstep: wait for `internal_wrench(k-1)`.
    Wait,
}

/// The options with their topics: owned by the arm node, called at three places (input, gate, step).
pub struct OptionsRuntime {
    pub options: Options,
    pub state: OptionsState,
    clock: StepClock,
    sub: Option<Subscription<InternalWrenchArray>>,
    publisher: Option<Publisher<GraspEstimate>>,
    f_obj: StepRing<Vector6<f64>, 16>,
    measured: Vec<Vector6<f64>>,
    waiting: Option<(i64, std::time::Instant)>,
    /// Steps computed with an older team input than `k-1` (lockstep patience ran out) / without any.
    pub late_team_inputs: u64,
    /// `/object/internal_wrench` messages dropped (wrong size, non-finite).
    pub bad_team_inputs: u64,
    /// The real object mass `m_o` (the target of the distribution).
    pub object_mass: f64,
    steps: u64,
    /// The kept `/{arm}/grasp_estimate` message (arm id, name and frame set once).
    estimate_msg: GraspEstimate,
}

impl OptionsRuntime {
    /// Reads the options and creates the subscription / publisher they need (none when all are off).
    pub fn new(
        node: &NodeHandle,
        s: &Params,
        t: &Tunables,
        ts: f64,
    ) -> Result<OptionsRuntime, NodeError> {
        let options = Options::from_params(s, t, ts)
            .map_err(|(param, reason)| NodeError::Config { param, reason })?;
        if let Some(w) = &options.common_mode_warning {
            coop_runtime::log_warn!(node.logger(), "{w}");
        }
        let rel = qos::reliable_state();
        let sub =
            if options.needs_team() {
                Some(node.subscription::<InternalWrenchArray>(
                    topics::OBJECT_INTERNAL_WRENCH,
                    rel.clone(),
                )?)
            } else {
                None
            };
        let publisher = if options.estimation.is_some() {
            Some(node.publisher::<GraspEstimate>(&own_topic(topics::grasp_estimate), rel)?)
        } else {
            None
        };
        let arm_name = node.namespace().trim_start_matches('/').to_string();
        let arm_id = options.index as u32 + 1;
        Ok(OptionsRuntime {
            state: options.state(),
            measured: vec![Vector6::zeros(); options.n_arms],
            options,
            clock: StepClock::from_secs(ts),
            sub,
            publisher,
            f_obj: StepRing::default(),
            waiting: None,
            late_team_inputs: 0,
            bad_team_inputs: 0,
            object_mass: t.object_mass,
            steps: 0,
            estimate_msg: GraspEstimate {
                header: Header {
                    stamp: Default::default(),
                    frame_id: frames::OBJECT.to_string(),
                },
                arm_id,
                arm_name,
                ..Default::default()
            },
        })
    }

    /// The receiver of `/object/internal_wrench` (never ready when no option needs it).
    pub fn receiver(&self) -> Receiver<InternalWrenchArray> {
        match &self.sub {
            Some(s) => s.receiver().clone(),
            None => never(),
        }
    }

    /// The estimator overrides the configured grasp.
    pub fn estimating(&self) -> bool {
        self.options.estimation.is_some()
    }

    /// Stores the net object wrench of a team input.
    pub fn on_internal_wrench(&mut self, m: &InternalWrenchArray) {
        if m.arms.len() != self.options.n_arms {
            self.bad_team_inputs += 1;
            return;
        }
        for (j, a) in m.arms.iter().enumerate() {
            let (f, t) = (&a.measured.force, &a.measured.torque);
            self.measured[j] = Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
        }
        if self
            .measured
            .iter()
            .any(|h| h.iter().any(|x| !x.is_finite()))
        {
            self.bad_team_inputs += 1;
            return;
        }
        let w = self.options.object_wrench(&self.measured);
        self.f_obj
            .insert(self.clock.step_of_time(&m.header.stamp), w);
    }

    /// The team input of step `k` (module doc: `k-1`, lockstep waits with a patience).
    pub fn team_input(&mut self, k: i64, first: bool, lockstep: bool) -> TeamInput {
        if !self.options.needs_team() || first {
            return TeamInput::None;
        }
        if let Some(w) = self.f_obj.get(k - 1) {
            self.waiting = None;
            return TeamInput::Ready(w);
        }
        let newest = self.f_obj.latest().filter(|(s, _)| *s < k);
        if !lockstep {
            return newest.map_or(TeamInput::None, |(_, w)| TeamInput::Ready(w));
        }
        match self.waiting {
            Some((s, t0)) if s == k => {
                if t0.elapsed() >= TEAM_INPUT_PATIENCE {
                    self.waiting = None;
                    self.late_team_inputs += 1;
                    newest.map_or(TeamInput::None, |(_, w)| TeamInput::Ready(w))
                } else {
                    TeamInput::Wait
                }
            }
            _ => {
                self.waiting = Some((k, std::time::Instant::now()));
                TeamInput::Wait
            }
        }
    }

    /// After `arm_step(k)`: the options' step (see [`Options::step`]) and the estimate's publication.
    #[allow(clippy::too_many_arguments)]
    pub fn after_step(
        &mut self,
        k: i64,
        input: TeamInput,
        grasp: &mut GraspGeometry,
        x_d: &mut Isometry3<f64>,
        wrench_ee: &Vector6<f64>,
        ee_rotation: &UnitQuaternion<f64>,
        object_twist: &Vector6<f64>,
        gravity_base: &Vector3<f64>,
    ) -> Result<(), NodeError> {
        let TeamInput::Ready(f_obj) = input else {
            return Ok(());
        };
        self.options.step(
            &mut self.state,
            grasp,
            x_d,
            wrench_ee,
            ee_rotation,
            object_twist,
            &f_obj,
            self.object_mass,
            gravity_base,
        );
        self.steps += 1;
        if let (Some(p), Some(out)) = (&self.publisher, self.state.last_estimate) {
            if self.steps.is_multiple_of(self.options.publish_every) {
                // the kept message is refilled (its strings were set once) and published as a
                // loaned copy: no allocation per publication
                let (r, q) = (&out.estimate.rho, out.estimate.eta.quaternion());
                let m = &mut self.estimate_msg;
                m.header.stamp = self.clock.stamp_of(k);
                m.rho = Point {
                    x: r.x,
                    y: r.y,
                    z: r.z,
                };
                m.eta = QuatMsg {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                };
                m.converged = out.converged;
                m.residual = out.position_step;
                p.publish_from(m)?;
            }
        }
        Ok(())
    }

    /// Gives a received `/object/internal_wrench` message back to its topic's pool (after
    /// [`Self::on_internal_wrench`]): the options' turn allocates nothing.
    pub fn recycle(&self, m: InternalWrenchArray) {
        if let Some(s) = &self.sub {
            s.recycle(m);
        }
    }

    /// The estimator's state for the diagnostics: (phase, resolution of the orientation (deg) and
    /// of the grasp point (m) the recent motion gives); `None` without estimation.
    pub fn estimator_status(&self) -> Option<(EstimatorPhase, f64, f64)> {
        self.state.last_estimate.map(|o| {
            (
                o.phase,
                o.resolution_orientation.to_degrees(),
                o.resolution_position,
            )
        })
    }
}

//! The supervisor component: the team's inputs in (every arm's `joint_reference`, every platform's
//! `cmd_vel`, the desired object twist, the hardware's `/clock`, the live `/object/internal_wrench`,
//! `/team/resume`), `/team/status` out.

use std::time::{Duration, Instant};

use crate::parameters::Params;
use coop_graph::topics;
use coop_lockstep::liveness::{silence_timeout, STATUS_PERIOD};
use coop_lockstep::status::DURATION_REACHED;
use coop_lockstep::{Mode, StepClock};
use coop_msgs::geometry_msgs::TwistStamped;
use coop_msgs::msg::{InternalWrenchArray, TeamStatus};
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::std_msgs::{Header, String as StringMsg};
use coop_msgs::trajectory_msgs::JointTrajectory;
use coop_runtime::{
    log_error, log_info, log_throttle, log_throttle_wall, log_warn, qos, LogLevel, NodeHandle,
    Publisher, Spin, Subscription, Turn,
};

use crate::force_limit::{ForceLimit, Magnitudes};
use crate::recorder_wait::{step_topics, RecorderWait, Verdict};
use crate::stand_in::StandIns;
use crate::start_gate::{Gate, StartGate};
use crate::watchdog::{arms_of, SourceKind, Watchdog};
use crate::NodeError;
use coop_control::base::ee_compensation;
use nalgebra::{Vector3, Vector6};

/// A gap between two turns longer than this means the supervisor itself was not running (starved by the
/// OS): its inputs could not be heard, so that time is not counted as anybody's silence.
pub const STALL: Duration = Duration::from_millis(500);

/// The supervisor looks at the watchdog at least this often.
const TICK: Duration = Duration::from_millis(10);

/// Once every arm answered step 0 (lockstep) or the start gate passed (realtime), RUNNING waits at most
/// this long (wall) for the live internal wrench, so that the force limit is armed before the team moves;
/// without an internal wrench node the team starts after it, unchecked (logged).
pub const INTERNAL_WRENCH_WAIT: Duration = Duration::from_secs(1);

/// Queue depth of the live internal wrench: every message is a force-limit check, so none may be lost
/// while the supervisor sleeps between wake-ups ([`TICK`]) or is preempted. 1 s of a 1 kHz team, past the
/// realtime silence bound (0.3 s) after which the team is stopped anyway. (With the `reliable_state`
/// keep-last 10, a 20 ms force spike on one sensor went unjudged when the supervisor woke 10 ms late.)
pub const INTERNAL_WRENCH_DEPTH: usize = 1000;

/// What the supervisor recorded about a fault stop (its summary's `fault`).
#[derive(Debug, Clone, Default)]
pub struct FaultLog {
    pub reason: String,
    /// Hardware step at which the team was stopped.
    pub step: i64,
    /// Wall time from the last message of the silent source to the stop (silence faults), s.
    pub detect_wall_s: f64,
    /// Hardware time from the last step that source answered to the stop, s.
    pub detect_sim_s: f64,
    pub faulty_arms: Vec<String>,
}

/// The supervisor.
pub struct Supervisor {
    node: NodeHandle,
    mode: Mode,
    clock: StepClock,
    ts: f64,
    arms: Vec<String>,
    sub_refs: Vec<Subscription<JointTrajectory>>,
    sub_cmds: Vec<Subscription<TwistStamped>>,
    sub_twist: Subscription<TwistStamped>,
    sub_clock: Subscription<Clock>,
    sub_internal: Subscription<InternalWrenchArray>,
    sub_resume: Subscription<StringMsg>,
    pub_status: Publisher<TeamStatus>,
    watchdog: Watchdog,
    gate: StartGate,
    force: ForceLimit,
    magnitudes: Vec<Magnitudes>,
    over: Vec<usize>,
    /// Newest step of each arm's reference (-1: none yet).
    ref_step: Vec<i64>,
    /// Newest hardware step heard on /clock (-1: none yet).
    hw_step: i64,
    start_delay_steps: i64,
    /// Steps of the task after t_s (0: forever).
    duration_steps: i64,
    /// Start step t_s (None before RUNNING).
    ks: Option<i64>,
    /// The status now (the heartbeat republishes it) and when it was last sent.
    status: TeamStatus,
    last_sent: Instant,
    last_turn: Instant,
    fault: Option<FaultLog>,
    resumes: u64,
    refused_resumes: Vec<String>,
    /// Every status change: (wall s since start, hardware step, state, reason).
    changes: Vec<(f64, i64, u8, String)>,
    summary_file: String,
    t0: Instant,
    internal_heard: bool,
    /// Lockstep: when every arm's reference of step 0 was first in (the wait for the internal wrench).
    refs_complete_at: Option<Instant>,
    /// Internal wrench messages dropped for a non-finite value.
    non_finite_internal: u64,
    /// Live internal wrench messages taken (each one a force-limit check unless non-finite).
    internal_judged: u64,
    /// Realtime: the start gate passed (its window's on-time share, when): RUNNING waits for the live
    /// internal wrench, at most [`INTERNAL_WRENCH_WAIT`].
    gate_passed: Option<(f64, Instant)>,
    /// Lockstep: the recorder the start waits for (`recorder.node`).
    recorder: RecorderWait,
    platforms: Vec<String>,
    /// Realtime: the stand-ins for silent base coordinators during a stop ([`crate::stand_in`]) and
    /// their cmd_vel publishers, one per platform (none in lockstep: the hardware waits there for every
    /// coordinator's cmd_vel, a dead one's platform does not move).
    stand_ins: StandIns,
    pub_cmds: Vec<Publisher<TwistStamped>>,
    pub_comps: Vec<Publisher<TwistStamped>>,
    stand_in_cmd: TwistStamped,
}

impl Spin for Supervisor {
    type Error = NodeError;

    /// Takes every queued input, decides (start, stop, resume, the task's end), and republishes the
    /// status every [`STATUS_PERIOD`]; wakes at least every 10 ms.
    fn spin_once(&mut self, now: Instant) -> Result<Turn, NodeError> {
        let gap = now.saturating_duration_since(self.last_turn);
        if gap > STALL {
            self.watchdog.shift(gap, now);
        }
        self.last_turn = now;
        let busy = self.drain(now)?;
        self.decide(now)?;
        if now.saturating_duration_since(self.last_sent) >= STATUS_PERIOD {
            self.send()?;
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: Some((self.last_sent + STATUS_PERIOD).min(now + TICK)),
            }
        })
    }
}

impl Supervisor {
    pub fn new(node: NodeHandle) -> Result<Supervisor, NodeError> {
        let p = Params::from_store(node.params())?;
        let mode = Mode::parse(&p.mode).map_err(|reason| NodeError::Config {
            param: "mode".into(),
            reason,
        })?;
        let ts = p.ts;
        let (arms, platforms) = (p.team.arms, p.team.platforms);
        let rel = qos::reliable_state();
        let mut sub_refs = vec![];
        for a in &arms {
            sub_refs.push(node.subscription(&topics::joint_reference(a), rel.clone())?);
        }
        let mut sub_cmds = vec![];
        for pl in &platforms {
            sub_cmds.push(node.subscription(&topics::cmd_vel(pl), rel.clone())?);
        }
        let sub_twist = node.subscription(topics::OBJECT_DESIRED_TWIST, rel.clone())?;
        let sub_clock = node.subscription(topics::CLOCK, qos::clock())?;
        let sub_internal = node.subscription(
            topics::OBJECT_INTERNAL_WRENCH,
            rel.clone().history(qos::History::KeepLast {
                depth: INTERNAL_WRENCH_DEPTH,
            }),
        )?;
        let (mut pub_cmds, mut pub_comps) = (vec![], vec![]);
        if mode == Mode::Realtime {
            for pl in &platforms {
                pub_cmds.push(node.publisher(&topics::cmd_vel(pl), rel.clone())?);
                pub_comps.push(node.publisher(&topics::ee_compensation(pl), rel.clone())?);
            }
        }
        let sub_resume = node.subscription(topics::TEAM_RESUME, rel)?;
        let pub_status = node.publisher(topics::TEAM_STATUS, qos::latched())?;
        let recorder = RecorderWait::new(
            &node,
            &p.recorder.node,
            Duration::from_secs_f64(p.recorder.timeout),
        )?;
        let bound = silence_timeout(mode, p.stale_stop_timeout);
        let start_delay = p.start_delay;
        let n = arms.len();
        let now = Instant::now();
        let status = TeamStatus {
            header: Header {
                stamp: StepClock::from_secs(ts).stamp_of(0),
                frame_id: String::new(),
            },
            state: TeamStatus::WAITING,
            reason: "waiting for every arm's first joint reference".into(),
            arm_names: arms.clone(),
            arm_ready: vec![false; n],
            arm_fault: vec![false; n],
        };
        log_info!(
            node.logger(),
            "{} up ({mode:?}): watching {} arms, {} platforms, the trajectory and the hardware (silence bound {:.3} s); owns {}",
            node.fully_qualified_name(),
            n,
            platforms.len(),
            bound.as_secs_f64(),
            topics::TEAM_STATUS
        );
        let mut s = Supervisor {
            mode,
            clock: StepClock::from_secs(ts),
            ts,
            watchdog: Watchdog::new(&arms, &platforms, bound),
            gate: StartGate::new(
                (p.start_settling_time / ts).round() as u64,
                p.start_min_on_time_share,
                Duration::from_secs_f64(p.start_timeout),
            ),
            force: ForceLimit::new(p.internal_force_limit, p.internal_torque_limit, n),
            magnitudes: Vec::with_capacity(n),
            over: Vec::with_capacity(n),
            ref_step: vec![-1; n],
            hw_step: -1,
            start_delay_steps: ((start_delay / ts).round() as i64).max(20),
            duration_steps: (p.duration / ts).round() as i64,
            ks: None,
            status,
            last_sent: now,
            last_turn: now,
            fault: None,
            resumes: 0,
            refused_resumes: vec![],
            changes: vec![],
            summary_file: p.summary_file,
            t0: now,
            internal_heard: false,
            refs_complete_at: None,
            non_finite_internal: 0,
            internal_judged: 0,
            gate_passed: None,
            recorder,
            stand_ins: StandIns::new(
                platforms.len(),
                (p.stop.linear_deceleration, p.stop.angular_deceleration),
                now,
            ),
            pub_cmds,
            pub_comps,
            stand_in_cmd: TwistStamped::default(),
            platforms,
            arms,
            sub_refs,
            sub_cmds,
            sub_twist,
            sub_clock,
            sub_internal,
            sub_resume,
            pub_status,
            node,
        };
        s.change(TeamStatus::WAITING, s.status.reason.clone(), 0)?;
        Ok(s)
    }

    /// Loops until shutdown ([`coop_runtime::spin_alone`] over [`Spin::spin_once`]), then publishes
    /// STOPPED "shutdown requested" and writes the summary.
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        let r = coop_runtime::spin_alone(&mut self, &node);
        self.finish()?;
        r
    }

    /// The end: STOPPED "shutdown requested" (unless already stopped), the summary file.
    pub fn finish(&mut self) -> Result<(), NodeError> {
        if self.status.state != TeamStatus::STOPPED {
            let k = self.hw_step.max(0);
            self.change(TeamStatus::STOPPED, "shutdown requested".into(), k)?;
        }
        if self.summary_file.is_empty() {
            return Ok(());
        }
        let v = serde_json::json!({
            "mode": self.mode.as_str(),
            "arms": self.arms,
            "start_step": self.ks,
            "last_hardware_step": self.hw_step,
            "changes": self.changes.iter().map(|(t, k, s, r)| serde_json::json!({
                "wall_s": t, "step": k, "state": s, "reason": r,
            })).collect::<Vec<_>>(),
            "fault": self.fault.as_ref().map(|f| serde_json::json!({
                "reason": f.reason,
                "step": f.step,
                "detect_wall_s": f.detect_wall_s,
                "detect_sim_s": f.detect_sim_s,
                "faulty_arms": f.faulty_arms,
            })),
            "resumes": self.resumes,
            "refused_resumes": self.refused_resumes,
            "start_gate": {
                "windows": self.gate.windows,
                "best_share": self.gate.best_share,
            },
            "internal_wrench_heard": self.internal_heard,
            "internal_wrench_judged": self.internal_judged,
            "recorder_wait": self.recorder.summary(),
            "internal_wrench_non_finite_dropped": self.non_finite_internal,
            "peak_live_internal_force": self.force.peak_force,
            "internal_force_limit": self.force.force_limit,
            "internal_torque_limit": self.force.torque_limit,
        });
        std::fs::write(
            &self.summary_file,
            serde_json::to_string_pretty(&v).expect("json"),
        )
        .map_err(|source| NodeError::Io {
            what: format!("summary_file {}", self.summary_file),
            source,
        })
    }

    /// Takes every queued input; true if anything arrived.
    fn drain(&mut self, now: Instant) -> Result<bool, NodeError> {
        let mut any = self.recorder.drain();
        for i in 0..self.sub_refs.len() {
            while let Some(m) = self.sub_refs[i].try_recv() {
                let k = self.clock.step_of_time(&m.header.stamp);
                self.ref_step[i] = self.ref_step[i].max(k);
                self.watchdog.heard_at(SourceKind::Arm(i), k, now);
                self.sub_refs[i].recycle(m);
                any = true;
            }
        }
        for j in 0..self.sub_cmds.len() {
            while let Some(m) = self.sub_cmds[j].try_recv() {
                let k = self.clock.step_of_time(&m.header.stamp);
                let (l, a) = (&m.twist.linear, &m.twist.angular);
                if self.stand_ins.heard(j, k, [l.x, l.y, a.z]) {
                    self.watchdog.heard_at(SourceKind::Platform(j), k, now);
                }
                self.sub_cmds[j].recycle(m);
                any = true;
            }
        }
        while let Some(m) = self.sub_twist.try_recv() {
            let k = self.clock.step_of_time(&m.header.stamp);
            let (l, a) = (&m.twist.linear, &m.twist.angular);
            self.stand_ins.desired_object_speed(
                (l.x * l.x + l.y * l.y + l.z * l.z).sqrt(),
                (a.x * a.x + a.y * a.y + a.z * a.z).sqrt(),
            );
            self.watchdog.heard_at(SourceKind::Trajectory, k, now);
            self.sub_twist.recycle(m);
            any = true;
        }
        while let Some(m) = self.sub_clock.try_recv() {
            let k = self.clock.step_of_time(&m.clock);
            self.sub_clock.recycle(m);
            self.watchdog.heard_at(SourceKind::Hardware, k, now);
            any = true;
            if k > self.hw_step {
                self.hw_step = k;
                self.on_hardware_step(k)?;
            }
        }
        while let Some(m) = self.sub_internal.try_recv() {
            self.internal_heard = true;
            self.internal_judged += 1;
            self.magnitudes.clear();
            for a in &m.arms {
                let (f, t) = (&a.internal.force, &a.internal.torque);
                self.magnitudes.push((
                    (f.x * f.x + f.y * f.y + f.z * f.z).sqrt(),
                    (t.x * t.x + t.y * t.y + t.z * t.z).sqrt(),
                ));
            }
            let k = self.clock.step_of_time(&m.header.stamp);
            self.sub_internal.recycle(m);
            any = true;
            if self
                .magnitudes
                .iter()
                .any(|(f, t)| !(f.is_finite() && t.is_finite()))
            {
                // a malformed internal wrench is bad input, dropped and counted (the internal wrench node
                // drops non-finite sensor wrenches itself: this is not the sensors' state)
                self.non_finite_internal += 1;
                log_throttle!(
                    self.node.logger(),
                    LogLevel::Warn,
                    Duration::from_secs(1),
                    "dropped {} non-finite internal wrench message(s) (last of step {k})",
                    self.non_finite_internal
                );
                continue;
            }
            if self.status.state != TeamStatus::STOPPED {
                if let Some((i, why)) = self.force.check(&self.magnitudes, &mut self.over) {
                    let name = self.arms.get(i).cloned().unwrap_or_default();
                    let reason = format!("internal force limit at {name}: {why} (step {k})");
                    let over = self.over.clone();
                    self.fault_stop(reason, &over, 0.0, 0.0)?;
                }
            }
        }
        while let Some(m) = self.sub_resume.try_recv() {
            let data = m.data.clone();
            self.sub_resume.recycle(m);
            any = true;
            self.on_resume(&data, now)?;
        }
        Ok(any)
    }

    /// The hardware stepped to `k`: realtime, the start gate counts the cycle (every arm's reference of
    /// step k-1 heard before the clock of k: on time, as the hardware's loop needs it).
    fn on_hardware_step(&mut self, k: i64) -> Result<(), NodeError> {
        // (step 0 has no cycle before it to judge)
        if self.mode != Mode::Realtime
            || k == 0
            || self.status.state != TeamStatus::WAITING
            || self.ref_step.iter().any(|&s| s < 0)
        {
            return Ok(());
        }
        let now = Instant::now();
        if let Some((share, since)) = self.gate_passed {
            // the gate passed: the team starts once the force limit is armed, as in lockstep
            if !self.force_limit_ready(since, now) {
                return Ok(());
            }
            self.warn_if_unarmed("the start gate");
            self.gate_passed = None;
            let why = format!(
                "every arm's references arrived on time ({:.1} % of the settling window's cycles)",
                100.0 * share
            );
            return self.run_from(k + self.start_delay_steps, why);
        }
        let on_time = self.ref_step.iter().all(|&s| s >= k - 1);
        match self.gate.step(on_time, now) {
            Gate::Wait => Ok(()),
            Gate::Start(share) => {
                self.gate_passed = Some((share, now));
                self.on_hardware_step(k)
            }
            Gate::Refuse(why) => {
                log_error!(self.node.logger(), "{why}");
                self.change(TeamStatus::STOPPED, why, k)
            }
        }
    }

    /// Decisions after the inputs: lockstep start, the task's end, silent nodes.
    fn decide(&mut self, now: Instant) -> Result<(), NodeError> {
        match self.status.state {
            // lockstep: the hardware waits at step 0 for every arm's reference and RUNNING; the live
            // internal wrench of step 0 is judged first (it comes on another path than the references)
            TeamStatus::WAITING
                if self.mode == Mode::Lockstep && self.ref_step.iter().all(|&s| s >= 0) =>
            {
                let since = *self.refs_complete_at.get_or_insert(now);
                if self.force_limit_ready(since, now) && self.recorder_allows(now) {
                    self.warn_if_unarmed("step 0");
                    let s = self.hw_step.max(0) + 1 + self.start_delay_steps;
                    self.run_from(s, "every arm answered step 0".into())?;
                }
            }
            TeamStatus::RUNNING => {
                if let Some(ks) = self.ks {
                    // the hardware ends its run after publishing step ks + duration - 1
                    if self.duration_steps > 0 && self.hw_step >= ks + self.duration_steps - 1 {
                        let k = self.hw_step;
                        return self.change(TeamStatus::STOPPED, DURATION_REACHED.into(), k);
                    }
                }
                if let Some((text, kinds)) = self.watchdog.reason(now) {
                    let arms = arms_of(&kinds);
                    let (wall, sim) = self
                        .watchdog
                        .longest_silence(self.hw_step.max(0) as u64, self.ts, now)
                        .unwrap_or((0.0, 0.0));
                    self.fault_stop(text, &arms, wall, sim)?;
                }
            }
            _ => {}
        }
        if self.status.state == TeamStatus::STOPPED && !self.pub_cmds.is_empty() {
            self.stand_in(now)?;
        }
        Ok(())
    }

    /// Realtime, STOPPED: stands in for every base coordinator silent for the bound whose platform still
    /// moved ([`crate::stand_in`]), and publishes the stand-ins' cmd_vel every period.
    fn stand_in(&mut self, now: Instant) -> Result<(), NodeError> {
        for j in 0..self.pub_cmds.len() {
            if !self.watchdog.is_silent(SourceKind::Platform(j), now) {
                continue;
            }
            if let Some(r) = self.stand_ins.begin(j, now) {
                log_warn!(
                    self.node.logger(),
                    "{} base coordinator silent during the stop: the supervisor stands in on {}, its last cmd_vel ({:.4}, {:.4}, {:.4}) ramps to zero in {:.3} s",
                    self.platforms[j],
                    topics::cmd_vel(&self.platforms[j]),
                    r.u0[0],
                    r.u0[1],
                    r.u0[2],
                    r.duration
                );
            }
        }
        if !self.stand_ins.due(now) {
            return Ok(());
        }
        // the compensation only while no arm is faulty (the stop's: quiet for half the bound then) or
        // silent since: beside a dead arm (which its hardware holds) a live partner must hold too, not
        // push the object against it
        let arms_live = !self.status.arm_fault.iter().any(|&f| f)
            && (0..self.arms.len()).all(|i| !self.watchdog.is_silent(SourceKind::Arm(i), now));
        for j in 0..self.pub_cmds.len() {
            let Some(r) = &self.stand_ins.ramps[j] else {
                continue;
            };
            let u = r.velocity(now);
            let k = self.stand_ins.stamp_step(j, self.hw_step.max(0));
            let m = &mut self.stand_in_cmd;
            m.header.stamp = self.clock.stamp_of(k);
            m.header.frame_id.clear();
            m.header.frame_id.push_str(&self.platforms[j]);
            set_twist(m, &Vector6::new(u[0], u[1], 0.0, 0.0, 0.0, u[2]));
            self.pub_cmds[j].publish_from(m)?;
            if arms_live {
                // what the coordinator's ramp publishes with it: its arms' compensation (33)
                set_twist(m, &ee_compensation(&Vector3::new(u[0], u[1], u[2])));
                self.pub_comps[j].publish_from(m)?;
            }
        }
        Ok(())
    }

    /// Whether the start, ready otherwise `since`, may go on: the live internal wrench heard (the force
    /// limit armed), no force limit set, or [`INTERNAL_WRENCH_WAIT`] passed.
    fn force_limit_ready(&self, since: Instant, now: Instant) -> bool {
        self.internal_heard
            || !self.force.is_on()
            || now.saturating_duration_since(since) >= INTERNAL_WRENCH_WAIT
    }

    /// At the start: warns when a force limit is set but no live internal wrench was heard within
    /// [`INTERNAL_WRENCH_WAIT`] of `ready` (what the wait began with).
    fn warn_if_unarmed(&self, ready: &str) {
        if self.force.is_on() && !self.internal_heard {
            log_warn!(
                self.node.logger(),
                "no {} within {:.1} s of {ready}: the team starts without the internal-force limit",
                topics::OBJECT_INTERNAL_WRENCH,
                INTERNAL_WRENCH_WAIT.as_secs_f64()
            );
        }
    }

    /// Lockstep: whether the recorder the start waits for holds every step topic (or is waited for no
    /// longer: a warning says why).
    fn recorder_allows(&mut self, now: Instant) -> bool {
        let required = step_topics(&self.arms, &self.platforms, self.internal_heard);
        match self.recorder.verdict(&required, now) {
            Verdict::Wait => {
                log_throttle_wall!(
                    self.node.logger(),
                    LogLevel::Info,
                    Duration::from_secs(1),
                    "holding step 0 for the recorder: it does not hold every step topic from the first message yet"
                );
                false
            }
            Verdict::Start => true,
            Verdict::StartWithout(why) => {
                log_warn!(self.node.logger(), "{why}; the team starts");
                true
            }
        }
    }

    /// RUNNING with the trajectory starting at step `s`.
    fn run_from(&mut self, s: i64, why: String) -> Result<(), NodeError> {
        self.ks = Some(s);
        self.watchdog.reset(Instant::now());
        log_info!(
            self.node.logger(),
            "RUNNING: {why}; trajectory starts at t_s = {:.3} s",
            s as f64 * self.ts
        );
        self.change(TeamStatus::RUNNING, String::new(), s)
    }

    /// A fault: STOPPED with the reason, the arms flagged; the others make the controlled stop.
    fn fault_stop(
        &mut self,
        reason: String,
        arms: &[usize],
        detect_wall: f64,
        detect_sim: f64,
    ) -> Result<(), NodeError> {
        for &i in arms {
            if let Some(f) = self.status.arm_fault.get_mut(i) {
                *f = true;
            }
        }
        let k = self.hw_step.max(0);
        if self.fault.is_none() {
            self.fault = Some(FaultLog {
                reason: reason.clone(),
                step: k,
                detect_wall_s: detect_wall,
                detect_sim_s: detect_sim,
                faulty_arms: arms
                    .iter()
                    .filter_map(|&i| self.arms.get(i).cloned())
                    .collect(),
            });
        }
        log_error!(
            self.node.logger(),
            "STOPPED at step {k} (t = {:.3} s): fault: {reason}; controlled stop: the object decelerates to rest, then every arm holds; send {} to resume",
            k as f64 * self.ts,
            topics::TEAM_RESUME
        );
        // a resume sent before the fault does not count
        while let Some(m) = self.sub_resume.try_recv() {
            self.sub_resume.recycle(m);
        }
        self.change(TeamStatus::STOPPED, reason, k)
    }

    /// `/team/resume`: resumes a fault stop if every arm is heard again; anything else is logged.
    fn on_resume(&mut self, data: &str, now: Instant) -> Result<(), NodeError> {
        let fault = self.status.state == TeamStatus::STOPPED
            && coop_lockstep::status::is_fault(&self.status.reason)
            && self.ks.is_some();
        if !fault {
            log_info!(
                self.node.logger(),
                "{}: '{data}' while not stopped by a fault: nothing to resume",
                topics::TEAM_RESUME
            );
            return Ok(());
        }
        let silent: Vec<String> = self
            .watchdog
            .silent(now)
            .into_iter()
            .filter(|(i, _)| matches!(self.watchdog.sources[*i].kind, SourceKind::Arm(_)))
            .map(|(i, _)| self.watchdog.sources[i].label.clone())
            .collect();
        let k = self.hw_step.max(0);
        if !silent.is_empty() {
            let why = format!(
                "resume refused at step {k}: still silent: {}",
                silent.join(", ")
            );
            log_warn!(self.node.logger(), "{why}");
            self.refused_resumes.push(why);
            return Ok(());
        }
        self.resumes += 1;
        if self.stand_ins.end() {
            log_info!(
                self.node.logger(),
                "the stand-ins for silent base coordinators end with the resume"
            );
        }
        self.status.arm_fault.iter_mut().for_each(|f| *f = false);
        self.watchdog.reset(now);
        let why = format!("resumed at step {k} by {} ('{data}')", topics::TEAM_RESUME);
        log_info!(self.node.logger(), "RUNNING: {why}");
        let s = self.ks.unwrap_or(k);
        self.change(TeamStatus::RUNNING, why, s)
    }

    /// A new status: `state`, `reason`, stamped with step `stamp_step`; published at once.
    fn change(&mut self, state: u8, reason: String, stamp_step: i64) -> Result<(), NodeError> {
        self.status.state = state;
        self.status.header.stamp = self.clock.stamp_of(stamp_step);
        let ready = state == TeamStatus::RUNNING;
        self.status.arm_ready.iter_mut().for_each(|r| *r = ready);
        self.changes.push((
            self.t0.elapsed().as_secs_f64(),
            self.hw_step,
            state,
            reason.clone(),
        ));
        self.status.reason = reason;
        self.send()
    }

    fn send(&mut self) -> Result<(), NodeError> {
        self.last_sent = Instant::now();
        self.pub_status.publish_from(&self.status)?;
        Ok(())
    }
}

/// The twist `(linear; angular)` of `m` set to `v`.
fn set_twist(m: &mut TwistStamped, v: &Vector6<f64>) {
    let (l, a) = (&mut m.twist.linear, &mut m.twist.angular);
    (l.x, l.y, l.z, a.x, a.y, a.z) = (v[0], v[1], v[2], v[3], v[4], v[5]);
}

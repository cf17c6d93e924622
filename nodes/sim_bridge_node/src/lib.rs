//! # coop_sim_bridge_node: the simulated world as a ROS 2 node
//!
//! Owns a [`coop_world::World`] (the true team: arms on omnidirectional platforms rigidly grasping one object)
//! and connects it to the node suite with the lockstep protocol of the suite (docs/lockstep_protocol.md):
//!
//! - at step `k` it publishes `/clock` (t_k = k Ts), per arm `joint_states` (encoder readings, offsets
//!   included; velocities; commanded torques as efforts) and `wrench` (wrist F/T sensor, frame
//!   `armI_ft_sensor`), per platform `odom` (world -> platformK, as its odometry says: the wheel encoders'
//!   dead reckoning where the world models wheels) and `ground_truth` (the true pose), `/object/pose`, `/tf`
//!   (true) every `tf_every` steps,
//!   and once, latched, every robot's URDF on `/{robot}/robot_description`;
//! - `lockstep`: it then waits for `joint_reference(k)` of every arm and `cmd_vel(k-1)` of every platform
//!   (k = 0: zero velocity; step 0 also for the supervisor's RUNNING), resending step k's outputs every
//!   `resend_timeout` until they are all there, and steps the world to k+1. Deterministic: the world only
//!   ever sees the inputs of the step.
//! - `realtime`: it steps on the wall clock at 1/Ts with absolute deadlines, holding the last joint reference
//!   and cmd_vel it received (a cmd_vel older than `cmd_vel_timeout` is zero: the hardware's command
//!   timeout), and counts the references that were late (reference of step k not there when the world steps
//!   to k+1).
//!
//! It is the hardware, not the supervisor: it follows the supervisor's `/team/status` ([`stop`]). RUNNING's
//! stamp is the start time t_s of the trajectory; the run ends (exit 0, "duration reached") once
//! `t_k >= t_s + duration`, or on SIGINT/SIGTERM ("shutdown requested"). On STOPPED it makes the hardware's
//! part of the controlled stop ([`safety`]): the world steps on with the live references until the team is
//! at rest, then every arm is held; a RUNNING after it resumes; without one within `fault_hold_time` of the
//! hold the run ends (exit code 3); a refused start ends it with exit code 4. The true internal force (24) of
//! every arm is measured each step for the summary (`fault.internal_forces`: the oracle the tests judge a
//! stop by). Refused inputs (non-finite, wrong length, unknown joint names, out of order) are counted per
//! topic and reason on `/diagnostics` (1 Hz).
//!
//! Scheduling ([`stepping`]): the bridge is a sequence of non-blocking turns ([`Spin::spin_once`]), so a
//! container's one-thread executor can run it beside the other nodes; [`SimBridge::run`] is the
//! thread-per-node loop over the same turns (lockstep: one wake-up per step, when its last input arrived)
//! and [`SimBridge::finish`] writes the summary.
//!
//! The world is data: `world_file` (a [`coop_world::WorldConfig`] YAML, e.g. `params/world_paper.yaml`), with
//! the ROS parameters `world.*` / `uncertainty.*` overriding its truth (see [`setup`]).
//! Optional outputs for tests and tools: `summary_file` (JSON at exit: final state, hashes, timing) and
//! `trace_file` (CSV of the object and platform poses every `trace_every` steps).

pub mod errors;
mod inputs;
mod lockstep;
pub mod oracle;
pub mod outputs;
pub mod parameters;
#[rustfmt::skip]
pub mod parameters_generated;
mod realtime;
pub mod safety;
pub mod setup;
pub mod spike;
pub mod stepping;
mod stop;
pub mod summary;
mod turn;

use std::time::{Duration, Instant};

use coop_msgs::diagnostic_msgs::DiagnosticArray;
use coop_msgs::geometry_msgs::{PoseStamped, TwistStamped, WrenchStamped};
use coop_msgs::msg::TeamStatus;
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::String as StringMsg;
use coop_msgs::tf2_msgs::TFMessage;
use coop_msgs::trajectory_msgs::JointTrajectory;
use coop_runtime::{log_error, log_info, qos, NodeHandle, Publisher, Subscription};
use coop_world::{JointReference, World};
use crossbeam_channel::{Receiver, Select};
use std::sync::Arc;

use coop_lockstep::Mode;
use coop_lockstep::{diagnostics, DropTable, StepClock};
pub use errors::NodeError;
use outputs::Outputs;
pub use parameters::declare;
use safety::FaultRecord;
use setup::WorldOverrides;
use stepping::Stepping;
pub use stepping::{Spin, Turn};
use summary::{Summary, Tracer};

/// Default node name.
pub const DEFAULT_NAME: &str = "sim_bridge";

/// Depth of the lockstep input rings (steps buffered ahead).
pub const RING_DEPTH: usize = 4;

/// Room in the drop counters for (topic, reason) pairs per input source (arm, platform, other).
const DROP_PAIRS_PER_SOURCE: usize = 16;

/// Per-arm reference slot.
#[derive(Debug, Clone, Default)]
struct RefSlot {
    r: JointReference,
}

/// The bridge: world, publishers, subscriptions and protocol state.
pub struct SimBridge {
    node: NodeHandle,
    mode: Mode,
    ts: f64,
    clock: StepClock,
    duration: f64,
    tf_every: u64,
    resend_timeout: Duration,
    linger: Duration,
    arms: Vec<String>,
    platforms: Vec<String>,
    world: World,
    outputs: Outputs,
    pub_clock: Publisher<Clock>,
    pub_joint_states: Vec<Publisher<JointState>>,
    pub_wrench: Vec<Publisher<WrenchStamped>>,
    pub_odom: Vec<Publisher<Odometry>>,
    pub_ground_truth: Vec<Publisher<Odometry>>,
    pub_object: Publisher<PoseStamped>,
    pub_tf: Publisher<TFMessage>,
    _pub_descriptions: Vec<Publisher<StringMsg>>,
    sub_refs: Vec<Subscription<JointTrajectory>>,
    sub_cmds: Vec<Subscription<TwistStamped>>,
    summary_file: String,
    tracer: Option<Tracer>,
    trace_every: u64,
    /// Joint names of each arm (world order) and the permutation from a message's order, if it differs.
    joint_names: Vec<Vec<String>>,
    /// The safe stop: how long a held stop waits for a resume, the hardware's cmd_vel timeout (realtime),
    /// what happened (the true internal forces, the oracle: `outputs.summary.internal`).
    fault_hold_time: Duration,
    cmd_vel_timeout: Duration,
    fault: FaultRecord,
    arm_fault: Vec<bool>,
    drops: DropTable,
    sub_twist: Subscription<TwistStamped>,
    /// The supervisor's `/team/status` (the hardware follows it: [`stop`]).
    sub_status: Subscription<TeamStatus>,
    pub_diag: Publisher<DiagnosticArray>,
    last_diag: Instant,
    state_text: String,
    /// The loop state between turns ([`stepping`]).
    stepping: Stepping,
    /// Why the run ended (set by the turn that returned `Done`).
    end_reason: Option<String>,
    /// The newest desired object twist received is zero (the controlled stop's motion is at rest).
    desired_at_rest: bool,
    /// This process's CPU seconds when the timed window of `Summary::wall_time` opened (None before).
    cpu_at_wall_start: Option<f64>,
    /// Lockstep gather of the thread-per-node loop: every reference and cmd_vel marks its bit here, so
    /// [`SimBridge::run`] sleeps until every missing input of the step arrived (one wake-up per step).
    waits: Arc<coop_runtime::WaitSet>,
    ref_bits: Vec<u64>,
    cmd_bits: Vec<u64>,
}

impl SimBridge {
    /// Reads and validates the parameters, builds the world (errors name the file/parameter/reason), creates
    /// publishers and subscriptions and publishes the robot descriptions (latched).
    pub fn new(node: NodeHandle) -> Result<SimBridge, NodeError> {
        let p = parameters::Params::from_store(node.params())?;
        let mode = Mode::parse(&p.mode).map_err(|r| NodeError::Param {
            param: "mode".into(),
            reason: r,
        })?;
        let ts = p.ts;
        let clock = StepClock::from_secs(ts);
        let arms = p.team.arms.clone();
        let platforms = p.team.platforms.clone();
        let robots = p.team.robots.clone();
        let world_file = p.world_file.clone();
        let mut cfg = setup::load_world_file(std::path::Path::new(&world_file))?;
        let o = WorldOverrides {
            grasp_rho: p.world.grasp_rho.clone(),
            grasp_eta: p.world.grasp_eta.clone(),
            object_mass: p.world.object_mass,
            seed: p.world.seed,
            ideal: p.world.ideal.clone(),
            sensor_noise: p.world.sensor_noise.clone(),
            sensor_bias: p.world.sensor_bias.clone(),
            grip_closing_wrench: p.world.grip_closing_wrench.clone(),
            platform_delay: p.world.platform_delay.clone(),
            platform_lag: p.world.platform_lag.clone(),
            encoder_offsets: p.uncertainty.encoder_offsets.clone(),
            arm_length_scale: p.uncertainty.arm_length_scale.clone(),
            settle_time: p.settle_time,
            ts,
        };
        setup::apply(&mut cfg, &arms, &platforms, &robots, &o)?;
        let t0 = Instant::now();
        let world = World::new(&cfg).map_err(NodeError::World)?;
        log_info!(
            node.logger(),
            "world built from {world_file}: {} arms on {} platforms, settled {} s ({:.2} s wall)",
            world.num_arms(),
            world.num_platforms(),
            cfg.settle_time,
            t0.elapsed().as_secs_f64()
        );

        let rel = qos::reliable_state();
        let pub_clock = node.publisher::<Clock>(coop_graph::topics::CLOCK, rel.clone())?;
        let mut pub_joint_states = vec![];
        let mut pub_wrench = vec![];
        let mut sub_refs = vec![];
        for a in &arms {
            pub_joint_states
                .push(node.publisher(&coop_graph::topics::joint_states(a), rel.clone())?);
            pub_wrench.push(node.publisher(&coop_graph::topics::wrench(a), rel.clone())?);
            sub_refs.push(node.subscription(&coop_graph::topics::joint_reference(a), rel.clone())?);
        }
        let mut pub_odom = vec![];
        let mut pub_ground_truth = vec![];
        let mut sub_cmds = vec![];
        for pl in &platforms {
            pub_odom.push(node.publisher(&coop_graph::topics::odom(pl), rel.clone())?);
            pub_ground_truth
                .push(node.publisher(&coop_graph::topics::ground_truth(pl), rel.clone())?);
            sub_cmds.push(node.subscription(&coop_graph::topics::cmd_vel(pl), rel.clone())?);
        }
        let pub_object = node.publisher(coop_graph::topics::OBJECT_POSE, rel.clone())?;
        let pub_tf = node.publisher(coop_graph::topics::TF, rel.clone())?;
        let sub_status = node.subscription(coop_graph::topics::TEAM_STATUS, qos::latched())?;
        let mut pub_descriptions = vec![];
        for (k, r) in robots.iter().enumerate() {
            let file = setup::robot_urdf(&cfg, k);
            let xml = std::fs::read_to_string(&file).map_err(|e| NodeError::Urdf {
                file: file.clone(),
                reason: e.to_string(),
            })?;
            let publ = node.publisher::<StringMsg>(
                &coop_graph::topics::robot_description(r),
                qos::latched(),
            )?;
            publ.publish(StringMsg { data: xml })?;
            pub_descriptions.push(publ);
        }
        if !p.object_description.is_empty() {
            let file = cfg.resolve(std::path::Path::new(&p.object_description));
            let xml = std::fs::read_to_string(&file).map_err(|e| NodeError::Urdf {
                file: file.clone(),
                reason: e.to_string(),
            })?;
            let publ = node
                .publisher::<StringMsg>(coop_graph::topics::OBJECT_DESCRIPTION, qos::latched())?;
            publ.publish(StringMsg { data: xml })?;
            pub_descriptions.push(publ);
        }
        let mut world = world;
        let mut outputs = Outputs::new(&mut world, &arms, &platforms, &robots);
        outputs.spike = spike::WrenchSpike::from_params(&p).map_err(|reason| NodeError::Param {
            param: "fault_injection.wrench_spike".into(),
            reason,
        })?;
        let joint_names = (0..world.num_arms())
            .map(|i| world.joint_names(i).to_vec())
            .collect();
        let summary_file = p.summary_file.clone();
        let trace_file = p.trace_file.clone();
        let tracer = if trace_file.is_empty() {
            None
        } else {
            Some(Tracer::create(
                std::path::Path::new(&trace_file),
                &platforms,
            )?)
        };
        outputs.summary.internal = oracle::TrueInternalForces::new(&world);
        let sub_twist = node
            .subscription::<TwistStamped>(coop_graph::topics::OBJECT_DESIRED_TWIST, rel.clone())?;
        let waits = coop_runtime::WaitSet::new();
        let ref_bits = sub_refs
            .iter()
            .map(|s| s.wake_in(&waits))
            .collect::<Result<Vec<u64>, _>>()?;
        let cmd_bits = sub_cmds
            .iter()
            .map(|s| s.wake_in(&waits))
            .collect::<Result<Vec<u64>, _>>()?;
        let pub_diag = node.publisher::<DiagnosticArray>(safety::DIAGNOSTICS, rel.clone())?;
        Ok(SimBridge {
            fault_hold_time: Duration::from_secs_f64(p.fault_hold_time),
            cmd_vel_timeout: Duration::from_secs_f64(p.cmd_vel_timeout),
            fault: FaultRecord::default(),
            arm_fault: vec![false; arms.len()],
            drops: DropTable::with_capacity(
                DROP_PAIRS_PER_SOURCE * (arms.len() + platforms.len() + 1),
            ),
            sub_twist,
            sub_status,
            pub_diag,
            last_diag: Instant::now(),
            state_text: "WAITING".into(),
            stepping: Stepping::Start,
            end_reason: None,
            cpu_at_wall_start: None,
            desired_at_rest: true,
            waits,
            ref_bits,
            cmd_bits,
            mode,
            ts,
            clock,
            duration: p.duration,
            tf_every: p.tf_every.max(0) as u64,
            resend_timeout: Duration::from_secs_f64(p.resend_timeout),
            linger: Duration::from_secs_f64(p.linger),
            trace_every: p.trace_every.max(1) as u64,
            arms,
            platforms,
            world,
            outputs,
            pub_clock,
            pub_joint_states,
            pub_wrench,
            pub_odom,
            pub_ground_truth,
            pub_object,
            pub_tf,
            _pub_descriptions: pub_descriptions,
            sub_refs,
            sub_cmds,
            summary_file,
            tracer,
            joint_names,
            node,
        })
    }

    /// The world (for in-process tools and tests).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Runs until the duration is reached, a shutdown is requested or the world fails (the thread-per-node
    /// loop over [`Spin::spin_once`]); writes the summary and returns it.
    pub fn run(mut self) -> Result<Summary, NodeError> {
        let ended = self.spin_alone();
        self.finish(ended)
    }

    /// The thread-per-node loop: turns until `Done` or the shutdown; between turns it sleeps until a
    /// message arrives or the turn's deadline passes. Lockstep: while step k misses inputs it sleeps in
    /// the [`coop_runtime::WaitSet`] until all of them arrived (one wake-up per step, not one per input).
    fn spin_alone(&mut self) -> Result<(), NodeError> {
        let stop = self.node.shutdown().clone();
        let refs: Vec<Receiver<JointTrajectory>> =
            self.sub_refs.iter().map(|s| s.receiver().clone()).collect();
        let cmds: Vec<Receiver<TwistStamped>> =
            self.sub_cmds.iter().map(|s| s.receiver().clone()).collect();
        let twist = self.sub_twist.receiver().clone();
        let status = self.sub_status.receiver().clone();
        let mut sel = Select::new();
        for r in &refs {
            sel.recv(r);
        }
        for r in &cmds {
            sel.recv(r);
        }
        sel.recv(&twist);
        sel.recv(&status);
        sel.recv(stop.receiver());
        loop {
            if stop.is_triggered() {
                return Ok(());
            }
            let until = match self.spin_once(Instant::now())? {
                Turn::Busy => continue,
                Turn::Done => return Ok(()),
                Turn::Idle { until } => until,
            };
            let until = until.unwrap_or_else(|| Instant::now() + Duration::from_secs(1));
            if let Stepping::Lockstep(l) = &self.stepping {
                let mask = l.missing_mask(&self.ref_bits, &self.cmd_bits);
                if mask != 0 {
                    self.waits.clear();
                    // a message queued before the clear is seen here; one after it marks its bit
                    if sel.try_ready().is_err() {
                        self.waits
                            .wait_all(mask, until, Duration::from_millis(50), || {
                                stop.is_triggered()
                            });
                    }
                }
            }
            let _ = sel.ready_deadline(until);
        }
    }

    /// Ends the run: logs the reason (`ended`: the loop's result; Ok without a reason of
    /// its own = the shutdown), the final diagnostics, writes the summary, closes the container (linger)
    /// and returns the summary (Err: the failure, or [`NodeError::Fault`] after a fault stop).
    pub fn finish(mut self, ended: Result<(), NodeError>) -> Result<Summary, NodeError> {
        let (reason, err) = match ended {
            Ok(()) => (
                self.end_reason
                    .take()
                    .unwrap_or_else(|| "shutdown requested".to_string()),
                None,
            ),
            Err(e) => (format!("failed: {e}"), Some(e)),
        };
        self.outputs.summary.steps = self.stepping.step();
        if let Some(c) = self.cpu_at_wall_start {
            self.outputs.summary.process_cpu_time =
                coop_runtime::cpu_time::process_cpu_seconds() - c;
        }
        let rt = &self.outputs.summary.realtime;
        if self.mode == Mode::Realtime && rt.steps > 0 {
            log_info!(
                self.node.logger(),
                "realtime: {} steps, {:.1} % with every reference on time, {} late references, {} overruns, max lateness {:.0} us",
                rt.steps,
                100.0 * rt.on_time_steps as f64 / rt.steps as f64,
                rt.late_refs,
                rt.overruns,
                rt.max_lateness_us
            );
        }
        let k = self.outputs.summary.steps;
        log_info!(
            self.node.logger(),
            "STOPPED at step {k} (t = {:.3} s): {reason}",
            k as f64 * self.ts
        );
        self.outputs.summary.stop_reason = reason;
        self.fault.platform_speed_at_end = (0..self.world.num_platforms())
            .map(|j| self.world.platform_velocity(j).xy().norm())
            .fold(0.0, f64::max);
        self.outputs.summary.fault = self
            .fault
            .to_json(Some(&self.outputs.summary.internal), &self.arms);
        self.publish_diagnostics();
        self.outputs.summary.finish(&self.world);
        if let Some(t) = self.tracer.as_mut() {
            t.flush()?;
        }
        if !self.summary_file.is_empty() {
            self.outputs
                .summary
                .write(std::path::Path::new(&self.summary_file), self.ts)?;
        }
        self.node.container().close(self.linger);
        match err {
            Some(e) => Err(e),
            None if !self.fault.reason.is_empty()
                && self.outputs.summary.stop_reason.starts_with("fault") =>
            {
                Err(NodeError::Fault(self.outputs.summary.stop_reason.clone()))
            }
            None if self
                .outputs
                .summary
                .stop_reason
                .starts_with(coop_lockstep::status::REFUSED) =>
            {
                Err(NodeError::StartRefused(
                    self.outputs.summary.stop_reason.clone(),
                ))
            }
            None => Ok(self.outputs.summary.clone()),
        }
    }

    /// The 1 Hz DiagnosticArray on /diagnostics: refused inputs per topic and reason, team state, peaks.
    fn publish_diagnostics(&mut self) {
        self.last_diag = Instant::now();
        let k = self.outputs.summary.steps;
        let mut extra = vec![("step".to_string(), k.to_string())];
        for (i, a) in self.arms.iter().enumerate() {
            extra.push((
                format!("{a} internal force peak N"),
                format!(
                    "{:.3}",
                    self.outputs
                        .summary
                        .internal
                        .peak_force
                        .get(i)
                        .copied()
                        .unwrap_or(0.0)
                ),
            ));
        }
        let msg = diagnostics::diagnostic_array(
            self.node.fully_qualified_name(),
            self.clock.stamp_of(k as i64),
            diagnostics::level(&self.drops, self.state_text.starts_with("STOPPED")),
            self.state_text.clone(),
            &self.drops,
            extra,
        );
        if let Err(e) = self.pub_diag.publish(msg) {
            log_error!(self.node.logger(), "diagnostics: {e}");
        }
    }

    /// The periodic outputs that are due: the 1 Hz diagnostics.
    fn maybe_periodic(&mut self) {
        if self.last_diag.elapsed() >= Duration::from_secs(1) {
            self.publish_diagnostics();
        }
    }

    /// When the next periodic output is due.
    fn next_periodic(&self) -> Instant {
        self.last_diag + Duration::from_secs(1)
    }

    /// Lockstep, during a controlled stop: a step incomplete this long (a node went silent) holds the
    /// world there (two resend periods: resends recover a lost sample within one).
    fn stop_hold_after(&self) -> Duration {
        2 * self.resend_timeout
    }

    /// Fills and publishes the outputs of step `k` (the world's current state).
    fn publish_step(&mut self, k: u64) -> Result<(), NodeError> {
        let with_tf = self.tf_every > 0 && k.is_multiple_of(self.tf_every);
        self.outputs.fill(&mut self.world, k, self.clock, with_tf);
        self.outputs.summary.latency.published(k);
        self.outputs.summary.internal.track(&self.world, k);
        self.publish_cached(with_tf)?;
        if let Some(t) = self.tracer.as_mut() {
            if k.is_multiple_of(self.trace_every) {
                t.row(k, self.ts, &self.world)?;
            }
        }
        Ok(())
    }

    /// Publishes the cached outputs of the current step (first send and resends).
    fn publish_cached(&self, with_tf: bool) -> Result<(), NodeError> {
        // In-memory subscribers get their messages of the step together when this ends (an arm
        // wakes once for its joint state and wrench, not once for each).
        // The outputs stay cached here (resends): each is published as a copy made in a loaned message
        // of its topic's pool (no allocation once the pool's messages have the outputs' sizes).
        let _batch = coop_runtime::Batch::begin();
        let o = &self.outputs;
        self.pub_clock.publish_from(&o.clock)?;
        for (p, m) in self.pub_joint_states.iter().zip(&o.joint_states) {
            p.publish_from(m)?;
        }
        for (p, m) in self.pub_wrench.iter().zip(&o.wrenches) {
            p.publish_from(m)?;
        }
        for (p, m) in self.pub_odom.iter().zip(&o.odoms) {
            p.publish_from(m)?;
        }
        for (p, m) in self.pub_ground_truth.iter().zip(&o.ground_truths) {
            p.publish_from(m)?;
        }
        self.pub_object.publish_from(&o.object_pose)?;
        if with_tf {
            self.pub_tf.publish_from(&o.tf)?;
        }
        Ok(())
    }

    fn duration_reached(&self, k: u64, ks: Option<u64>) -> bool {
        match ks {
            Some(ks) if self.duration > 0.0 => {
                k >= ks && (k - ks) as f64 * self.ts >= self.duration - 0.5 * self.ts
            }
            _ => false,
        }
    }
}

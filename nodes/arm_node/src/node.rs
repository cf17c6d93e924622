//! The arm node component ([`ArmNode`]): its set-up ([`ArmNode::new`]) and its turn ([`Spin`]), which
//! hands each received message to the pieces of the crate (module graph: crate doc) and computes every
//! step that became complete.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use coop_control::arm_step::ArmParams;
use coop_control::clik::ClikParams;
use coop_control::kinematics::ArmKinematics;
use coop_control::tare::SensorTare;
use coop_graph::topics;
use coop_lockstep::{DropTable, Mode, StepClock};
use coop_model::Model;
use coop_msgs::geometry_msgs::{TwistStamped, WrenchStamped};
use coop_msgs::msg::InternalWrenchArray;
use coop_msgs::sensor_msgs::JointState;
use coop_runtime::{log_info, qos, spin_alone, NodeHandle, Receiver, Spin, Subscription, Turn};
use nalgebra::Vector6;

use crate::compute::Control;
use crate::inputs::{parse_joint_state, parse_twist, parse_wrench};
use crate::kinematics::{ModelKinematics, ARM_DOF};
use crate::options_runtime::{OptionsRuntime, TeamInput};
use crate::outputs::Outputs;
use crate::params::{validate, Params, Tunables};
use crate::protocol::{drop, Arrival, Steps};
use crate::topics::own_topic;
use crate::{tuning, NodeError};

/// The arm node: one `arm_step` per step.
pub struct ArmNode {
    node: NodeHandle,
    /// The model's joint names (joint states are mapped onto their order).
    joint_names: Vec<String>,
    control: Control,
    steps: Steps,
    outputs: Outputs,
    js_sub: Subscription<JointState>,
    wr_sub: Subscription<WrenchStamped>,
    tw_sub: Subscription<TwistStamped>,
    comp_sub: Subscription<TwistStamped>,
    tunables: Receiver<Tunables>,
    /// Issue 9 options (internal-force feedback, grasp estimation, load share): off by default.
    opts: OptionsRuntime,
    /// The options' /team internal-wrench queue (`never()` without one).
    team_rx: Receiver<InternalWrenchArray>,
    /// Since when no input arrived (the 100 ms waiting report and stale check).
    quiet_since: Instant,
    /// Calls of `~/tare` so far (the service thread counts) and how many of them were taken.
    tare_requests: Arc<AtomicU64>,
    tare_requests_taken: u64,
}

/// The arm node's sensor-tare service, `~/tare` (std_srvs/srv/Trigger).
pub const TARE_SERVICE: &str = "tare";

impl ArmNode {
    /// Validates the parameters, loads the arm chain from the URDF, creates topics.
    pub fn new(node: NodeHandle) -> Result<ArmNode, NodeError> {
        let store = Arc::clone(node.params());
        let bad = |param: &str, reason: String| NodeError::Config {
            param: param.to_string(),
            reason,
        };
        let p = Params::from_store(&store)?;
        let mode = Mode::parse(&p.mode).map_err(|r| bad("mode", r))?;
        let ts = p.ts;
        let t = validate(&p).map_err(|r| bad("(validation)", r))?;
        let urdf = p.urdf.clone();
        if urdf.is_empty() {
            return Err(bad(
                "urdf",
                "no robot description given (-p urdf:=path/robotN.urdf)".into(),
            ));
        }
        let (root, tip, sensor) = (
            p.root_link.clone(),
            p.tip_link.clone(),
            p.sensor_link.clone(),
        );
        let chain =
            Model::from_urdf_chain(&urdf, &root, &tip).map_err(|e| bad("urdf", e.to_string()))?;
        let gravity_base = chain.gravity();
        let mut kin = ModelKinematics::new(chain, &urdf, &root, &tip)
            .map_err(|e| bad("root_link/tip_link", e.to_string()))?;
        let sensor_in_ee = kin
            .link_in_tip(&urdf, &sensor, &root)
            .map_err(|e| bad("sensor_link", e.to_string()))?;
        // mount of the chain root in the platform (URDF root) frame: must not move
        let full = Model::from_urdf_file(&urdf).map_err(|e| bad("urdf", e.to_string()))?;
        let rf = full
            .frame_id(&root)
            .ok_or_else(|| bad("root_link", format!("{urdf}: no link '{root}'")))?;
        if full.frames()[rf].parent.is_some() {
            return Err(bad("root_link", format!("{urdf}: '{root}' moves with a joint; the chain root must be fixed to the platform")));
        }
        let base_in_platform = full.frames()[rf].placement.to_isometry();
        let joint_names = kin.joint_names().to_vec();
        let mut clik = ClikParams::new(ts, kin.limits());
        clik.kp = Vector6::repeat(t.ik_gain);
        clik.damping_max = t.ik_damping_max;
        clik.sigma_threshold = t.ik_sigma_threshold;
        clik.k_joint_limit = t.ik_nullspace_gain;
        let params = ArmParams {
            ts,
            grasp: t.grasp,
            n_arms: t.n_arms,
            object_mass: t.object_mass,
            gravity_compensation: t.gravity_compensation,
            gravity_base,
            base_in_platform,
            tool_mass: t.tool_mass,
            tool_com: t.tool_com,
            impedance: t.impedance.clone(),
            clik,
        };
        params
            .validate()
            .map_err(|e| bad("(arm parameters)", e.to_string()))?;
        let opts = OptionsRuntime::new(&node, &p, &t, ts)?;
        let mut params = params;
        params.object_mass = opts.options.compensation_mass(t.object_mass);
        let platform = p.platform.clone();
        let rel = qos::reliable_state();
        let js_sub =
            node.subscription::<JointState>(&own_topic(topics::joint_states), rel.clone())?;
        let wr_sub = node.subscription::<WrenchStamped>(&own_topic(topics::wrench), rel.clone())?;
        let tw_sub =
            node.subscription::<TwistStamped>(topics::OBJECT_DESIRED_TWIST, rel.clone())?;
        let comp_sub =
            node.subscription::<TwistStamped>(&topics::ee_compensation(&platform), rel)?;
        let clock = StepClock::from_secs(ts);
        let outputs = Outputs::new(
            &node,
            clock,
            &platform,
            joint_names.clone(),
            // the arm's name is its namespace (`/arm1/arm`), as the sim bridge's sensor frames are named
            &coop_graph::frames::arm_ft_sensor(node.namespace().trim_start_matches('/')),
        )?;
        let tunables = tuning::spawn(&node)?;
        // the sensor tare: at start if asked, and on every call of ~/tare (std_srvs/Trigger), handed to the
        // control path by a counter (the service thread never touches the controller)
        let mut tare = SensorTare::new(
            p.tare.samples as usize,
            (p.tare.blend_time / ts).round() as usize,
        );
        if p.tare.at_start {
            tare.request_initial();
        }
        let tare_requests = Arc::new(AtomicU64::new(0));
        {
            let (requests, notify) = (Arc::clone(&tare_requests), Arc::clone(node.notify()));
            let (n, blend) = (tare.samples(), p.tare.blend_time);
            node.trigger_service(TARE_SERVICE, move || {
                requests.fetch_add(1, Ordering::Relaxed);
                notify.notify();
                (
                    true,
                    format!(
                        "tare requested: the next {n} steps' wrench minus its expected value is the new offset, blended in over {blend} s"
                    ),
                )
            })?;
        }
        log_info!(
            node.logger(),
            "{} up ({mode:?}, ts {ts} s): chain {root} -> {tip} of {urdf}, joints {joint_names:?}, sensor {sensor}, platform {platform}",
            node.fully_qualified_name()
        );
        Ok(ArmNode {
            steps: Steps::new(mode, clock, &platform, t.stale_timeout),
            control: Control::new(kin, params, sensor_in_ee, tare),
            tare_requests,
            tare_requests_taken: 0,
            outputs,
            joint_names,
            js_sub,
            wr_sub,
            tw_sub,
            comp_sub,
            tunables,
            team_rx: opts.receiver(),
            quiet_since: Instant::now(),
            opts,
            node,
        })
    }

    /// Inputs dropped so far, per topic and reason (indices in [`drop`]).
    pub fn drops(&self) -> &DropTable {
        self.steps.drops()
    }

    /// Loops until shutdown ([`spin_alone`] over [`Spin::spin_once`]).
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        spin_alone(&mut self, &node)
    }

    /// A joint state or wrench of step `k` that is not new: a resend republishes the cached outputs, a
    /// past one is counted. True if `k` is not new.
    fn old_step(&mut self, k: i64) -> Result<bool, NodeError> {
        match self.steps.arrival(k) {
            Arrival::New => Ok(false),
            Arrival::Resend => {
                self.outputs.republish()?;
                Ok(true)
            }
            Arrival::Past => Ok(true),
        }
    }

    fn on_joint_state(&mut self, m: &JointState) -> Result<(), NodeError> {
        let k = self.steps.clock().step_of_time(&m.header.stamp);
        let mut q = [0.0; ARM_DOF];
        if let Err(p) = parse_joint_state(m, &self.joint_names, &mut q) {
            self.steps.refuse_joint_state(p);
            return Ok(());
        }
        if !self.steps.check_grid(&m.header.stamp, k)? {
            return Ok(());
        }
        self.steps.joint_state_arrived();
        if self.old_step(k)? {
            return Ok(());
        }
        if self.steps.has_joint_state(k) {
            // the sim bridge resends the step this arm waits for: what the wait may lack is the
            // coordinator's ee_compensation(k-1), which needs this arm's ee_pose(k-1); its outputs of the
            // last computed step go again (a lost ee_pose(k-1) would otherwise stall the team for good)
            self.outputs.republish()?;
        }
        self.steps.insert_joint_state(k, q);
        // x_i is FK of the measured q: published at once, so the coordinator need not wait for the step
        let x = self.control.ee_pose(&q);
        self.outputs.publish_ee_pose(k, &x)
    }

    fn on_wrench(&mut self, m: &WrenchStamped) -> Result<(), NodeError> {
        let k = self.steps.clock().step_of_time(&m.header.stamp);
        let Some(w) = parse_wrench(m) else {
            self.steps.count(drop::WRENCH_NON_FINITE);
            return Ok(());
        };
        if self.old_step(k)? {
            return Ok(());
        }
        self.steps.insert_wrench(k, w);
        Ok(())
    }

    fn on_twist(&mut self, m: &TwistStamped) {
        match parse_twist(m) {
            Some(v) => {
                let k = self.steps.clock().step_of_time(&m.header.stamp);
                self.steps.offer_twist(k, v);
            }
            None => self.steps.count(drop::TWIST_NON_FINITE),
        }
    }

    fn on_compensation(&mut self, m: &TwistStamped) {
        match parse_twist(m) {
            Some(v) => {
                let k = self.steps.clock().step_of_time(&m.header.stamp);
                self.steps.offer_compensation(k, v);
            }
            None => self.steps.count(drop::COMPENSATION_NON_FINITE),
        }
    }

    /// Computes the next step whose inputs are complete ([`Steps::next_step`], the options' team
    /// input), publishes and caches its outputs. Returns true if a step was computed.
    fn try_compute(&mut self) -> Result<bool, NodeError> {
        let Some(s) = self.steps.next_step() else {
            return Ok(false);
        };
        let first = self.steps.last_step().is_none();
        let lockstep = self.steps.mode() == Mode::Lockstep;
        let team = self.opts.team_input(s.k, first, lockstep);
        if team == TeamInput::Wait {
            return Ok(false);
        }
        let (pos, vel, acc) =
            self.control
                .step(&s, team, &mut self.opts, &mut self.steps, &self.node)?;
        let x = self.control.ee_pose(&s.q);
        // the offset the next step subtracts, stamped with that step, before the reference that lets the
        // sim bridge publish that step's wrench
        let offset = self
            .outputs
            .publish_sensor_offset(s.k + 1, &self.control.tare.offset());
        let published = self.outputs.publish_reference(s.k, &pos, &vel, &acc, &x);
        self.steps.computed(s.k);
        offset?;
        published?;
        Ok(true)
    }
}

/// Period of the waiting report and the stale check while no input arrives.
const QUIET: Duration = Duration::from_millis(100);
/// Period of the diagnostics.
const DIAG_PERIOD: Duration = Duration::from_secs(1);

impl Spin for ArmNode {
    type Error = NodeError;

    /// Takes one message of each input in a fixed order (joint state, wrench, desired twist,
    /// compensation, /team internal wrenches) and computes every step that became complete,
    /// until the queues are empty; then new gains, drop reports, the 1 Hz diagnostics, and the
    /// waiting report / stale check after 100 ms without input.
    fn spin_once(&mut self, now: std::time::Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        let asked = self.tare_requests.load(Ordering::Relaxed);
        if asked != self.tare_requests_taken {
            self.tare_requests_taken = asked;
            let started = self.control.tare.request();
            log_info!(
                self.node.logger(),
                "~/{TARE_SERVICE}: {}",
                if started {
                    format!(
                        "taring the sensor over the next {} steps",
                        self.control.tare.samples()
                    )
                } else {
                    "a tare is averaging already; the request joins it".into()
                }
            );
        }
        loop {
            let mut got = false;
            // every received message goes back to its topic's pool after its handler
            if let Some(m) = self.js_sub.try_recv() {
                let r = self.on_joint_state(&m);
                self.js_sub.recycle(m);
                r?;
                got = true;
            }
            if let Some(m) = self.wr_sub.try_recv() {
                let r = self.on_wrench(&m);
                self.wr_sub.recycle(m);
                r?;
                got = true;
            }
            if let Some(m) = self.tw_sub.try_recv() {
                self.on_twist(&m);
                self.tw_sub.recycle(m);
                got = true;
            }
            if let Some(m) = self.comp_sub.try_recv() {
                self.on_compensation(&m);
                self.comp_sub.recycle(m);
                got = true;
            }
            if let Ok(m) = self.team_rx.try_recv() {
                self.opts.on_internal_wrench(&m);
                self.opts.recycle(m);
                got = true;
            }
            if let Ok(t) = self.tunables.try_recv() {
                tuning::apply(
                    t,
                    &mut self.control.params,
                    &mut self.opts,
                    &mut self.steps.stale_timeout,
                );
                got = true;
            }
            if !got {
                break;
            }
            busy = true;
            while self.try_compute()? {}
        }
        // also on idle turns: drops counted after a throttled report are reported once the
        // throttle allows (the node wakes at least every QUIET)
        self.steps.report_drops(&self.node);
        if busy {
            self.quiet_since = now;
        } else if now.duration_since(self.quiet_since) >= QUIET {
            self.steps.report_waiting(&self.node);
            self.steps.check_silence(&self.node);
            self.quiet_since = now;
        }
        if now.duration_since(self.outputs.last_diag) >= DIAG_PERIOD {
            self.outputs.publish_diagnostics(
                &self.node,
                self.steps.last_step(),
                self.steps.holding(),
                self.steps.drops(),
                self.opts.estimator_status(),
            );
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: Some((self.quiet_since + QUIET).min(self.outputs.last_diag + DIAG_PERIOD)),
            }
        })
    }
}

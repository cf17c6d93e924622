//! The arm node component: lockstep/realtime protocol around `coop_control::arm_step::arm_step`.

use std::sync::Arc;
use std::time::Duration;

use coop_control::arm_step::{arm_step, ArmInputs, ArmParams, ArmState};
use coop_control::clik::ClikParams;
use coop_control::kinematics::ArmKinematics;
use coop_graph::topics;
use coop_model::Model;
use coop_msgs::builtin_interfaces::Duration as RosDuration;
use coop_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion as QuatMsg, TwistStamped, WrenchStamped,
};
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::params::ParamStore;
use coop_runtime::{
    log_info, log_throttle, qos, select, spin_alone, LogLevel, NodeHandle, Publisher, Receiver,
    Spin, Subscription, Turn,
};
use crossbeam_channel::{bounded, Sender};
use nalgebra::{Isometry3, SVector, Vector6};

use crate::kinematics::{ModelKinematics, ARM_DOF};
use crate::params::{validate, Tunables};
use crate::topics::{own_topic, DIAGNOSTICS};
use crate::NodeError;
use coop_lockstep::{diagnostics, DropTable, Mode, StepClass, StepClock, StepRing};

/// The arm's drop counters: indices into its [`DropTable`] ([`ArmNode::drops`]), in the order of its
/// diagnostics. Part of the total ("dropped total", the bad inputs): malformed or off-grid inputs; listed
/// aside: past steps, held steps and held non-finite outputs.
pub mod drop {
    pub const JOINT_STATE_NON_FINITE: usize = 0;
    pub const JOINT_STATE_LENGTH: usize = 1;
    pub const JOINT_STATE_NAMES: usize = 2;
    /// Joint states off this node's step grid (stamp not a multiple of `ts`) or skipping steps in lockstep.
    pub const JOINT_STATE_OFF_GRID: usize = 3;
    pub const WRENCH_NON_FINITE: usize = 4;
    pub const TWIST_NON_FINITE: usize = 5;
    /// Desired twists older than the last computed step (realtime: out of order).
    pub const TWIST_PAST_STEP: usize = 6;
    pub const COMPENSATION_NON_FINITE: usize = 7;
    /// Compensations older than the step before the last computed one (realtime: out of order).
    pub const COMPENSATION_PAST_STEP: usize = 8;
    /// Joint states and wrenches of a step older than the last computed one.
    pub const PAST_STEP: usize = 9;
    pub const HELD_STEPS: usize = 10;
    pub const OUTPUT_NON_FINITE: usize = 11;
}

/// The arm's counters (module [`drop`]) of its topics.
fn drop_table(platform: &str) -> DropTable {
    let js = own_topic(topics::joint_states);
    let wr = own_topic(topics::wrench);
    let tw = topics::OBJECT_DESIRED_TWIST;
    let comp = topics::ee_compensation(platform);
    let mut d = DropTable::with_capacity(12);
    let ids = [
        d.register(&js, "non-finite"),
        d.register(&js, "wrong length"),
        d.register(&js, "unknown joint names"),
        d.register(&js, "off the step grid"),
        d.register(&wr, "non-finite"),
        d.register(tw, "non-finite"),
        d.register_aside(tw, "past step"),
        d.register(&comp, "non-finite"),
        d.register_aside(&comp, "past step"),
        d.register_aside(&js, "past step (joint_states/wrench)"),
        d.register_aside("joint_reference", "held steps"),
        d.register_aside("joint_reference", "non-finite output held"),
    ];
    debug_assert_eq!(ids, std::array::from_fn::<usize, 12, _>(|i| i));
    d
}

/// Consecutive joint states off the step grid after which the node refuses to run (`ts` differs from the
/// sim bridge's): one stray packet is only dropped and counted.
pub const OFF_GRID_LIMIT: u32 = 3;

fn twist6(m: &TwistStamped) -> Vector6<f64> {
    let (l, a) = (&m.twist.linear, &m.twist.angular);
    Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
}

fn wrench6(m: &WrenchStamped) -> Vector6<f64> {
    let (f, t) = (&m.wrench.force, &m.wrench.torque);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

pub(crate) fn pose_msg(p: &Isometry3<f64>) -> Pose {
    let t = &p.translation.vector;
    let q = p.rotation.quaternion();
    Pose {
        position: Point {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        orientation: QuatMsg {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

/// Maps a JointState onto the model's joint order. `Err` names the problem.
pub fn parse_joint_state(
    m: &JointState,
    names: &[String],
    q: &mut [f64; ARM_DOF],
) -> Result<(), JointStateProblem> {
    if m.position.len() != m.name.len() || m.name.len() != ARM_DOF {
        return Err(JointStateProblem::Length);
    }
    for (j, want) in names.iter().enumerate() {
        let i = if m.name[j] == *want {
            j
        } else {
            match m.name.iter().position(|n| n == want) {
                Some(i) => i,
                None => return Err(JointStateProblem::Names),
            }
        };
        q[j] = m.position[i];
    }
    if q.iter().any(|x| !x.is_finite()) {
        return Err(JointStateProblem::NonFinite);
    }
    Ok(())
}

/// What is wrong with a joint state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointStateProblem {
    Length,
    Names,
    NonFinite,
}

struct Cached {
    step: i64,
    reference: JointTrajectory,
    ee_pose: PoseStamped,
}

/// The arm node: one `arm_step` per step.
pub struct ArmNode {
    node: NodeHandle,
    mode: Mode,
    clock: StepClock,
    platform: String,
    kin: ModelKinematics,
    params: ArmParams<ARM_DOF>,
    stale_timeout: f64,
    state: Option<ArmState<ARM_DOF>>,
    sensor_in_ee: Isometry3<f64>,
    joint_names: Vec<String>,
    js_sub: Subscription<JointState>,
    wr_sub: Subscription<WrenchStamped>,
    tw_sub: Subscription<TwistStamped>,
    comp_sub: Subscription<TwistStamped>,
    ref_pub: Publisher<JointTrajectory>,
    pose_pub: Publisher<PoseStamped>,
    tunables: Receiver<Tunables>,
    js: StepRing<[f64; ARM_DOF], 8>,
    wr: StepRing<Vector6<f64>, 8>,
    tw: StepRing<Vector6<f64>, 16>,
    comp: StepRing<Vector6<f64>, 8>,
    /// Issue 9 options (internal-force feedback, grasp estimation, load share): off by default.
    opts: crate::options_runtime::OptionsRuntime,
    /// The options' /team internal-wrench queue (`never()` without one).
    team_rx: Receiver<coop_msgs::msg::InternalWrenchArray>,
    /// Since when no input arrived (the 100 ms waiting report and stale check).
    quiet_since: std::time::Instant,
    last: Option<Cached>,
    drops: DropTable,
    /// (bad inputs, non-finite outputs) at the last drop report.
    reported: (u64, u64),
    drop_log: std::sync::atomic::AtomicI64,
    diag_pub: Publisher<coop_msgs::diagnostic_msgs::DiagnosticArray>,
    last_diag: std::time::Instant,
    /// Wall time of the last joint state (realtime stale check).
    last_js_wall: Option<std::time::Instant>,
    /// Last joint-state step on the grid and the consecutive off-grid count.
    last_js_step: Option<i64>,
    off_grid_run: u32,
    holding: Option<String>,
}

fn tuner(
    store: Arc<ParamStore>,
    tx: Sender<Tunables>,
    rx_own: Receiver<Tunables>,
    node: NodeHandle,
) {
    let changes = store.subscribe();
    let stop = node.shutdown().clone();
    loop {
        select! {
            recv(stop.receiver()) -> _ => return,
            recv(changes) -> c => {
                if c.is_err() { return; }
                while changes.try_recv().is_ok() {}
                match validate(&*store) {
                    Ok(t) => {
                        log_info!(
                            node.logger(),
                            "new gains applied from the next step: K {:?}, D {:?}, M {:?}, ik.gain {}",
                            t.impedance.gains.k.diagonal().as_slice(),
                            t.impedance.gains.d.diagonal().as_slice(),
                            t.impedance.gains.m.diagonal().as_slice(),
                            t.ik_gain
                        );
                        let _ = rx_own.try_recv(); // replace a not yet applied set
                        let _ = tx.try_send(t);
                        node.notify().notify(); // the loop applies them on its next turn
                    }
                    Err(e) => coop_runtime::log_error!(node.logger(), "accepted parameters do not validate: {e}"),
                }
            }
        }
    }
}

impl ArmNode {
    /// Validates the parameters, loads the arm chain from the URDF, creates topics.
    pub fn new(node: NodeHandle) -> Result<ArmNode, NodeError> {
        let store = Arc::clone(node.params());
        let bad = |param: &str, reason: String| NodeError::Config {
            param: param.to_string(),
            reason,
        };
        let s = |n: &str| store.get_string(n).unwrap_or_default();
        let mode = Mode::parse(&s("mode")).map_err(|r| bad("mode", r))?;
        let ts = store.get_f64("ts").unwrap_or(0.001);
        let t = validate(&*store).map_err(|r| bad("(validation)", r))?;
        let urdf = s("urdf");
        if urdf.is_empty() {
            return Err(bad(
                "urdf",
                "no robot description given (-p urdf:=path/robotN.urdf)".into(),
            ));
        }
        let (root, tip, sensor) = (s("root_link"), s("tip_link"), s("sensor_link"));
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
        let opts = crate::options_runtime::OptionsRuntime::new(&node, &*store, &t, ts)?;
        let mut params = params;
        params.object_mass = opts.options.compensation_mass(t.object_mass);
        let platform = s("platform");
        let rel = qos::reliable_state();
        let js_sub =
            node.subscription::<JointState>(&own_topic(topics::joint_states), rel.clone())?;
        let wr_sub = node.subscription::<WrenchStamped>(&own_topic(topics::wrench), rel.clone())?;
        let tw_sub =
            node.subscription::<TwistStamped>(topics::OBJECT_DESIRED_TWIST, rel.clone())?;
        let comp_sub =
            node.subscription::<TwistStamped>(&topics::ee_compensation(&platform), rel.clone())?;
        let ref_pub =
            node.publisher::<JointTrajectory>(&own_topic(topics::joint_reference), rel.clone())?;
        let pose_pub = node.publisher::<PoseStamped>(&own_topic(topics::ee_pose), rel.clone())?;
        let diag_pub =
            node.publisher::<coop_msgs::diagnostic_msgs::DiagnosticArray>(DIAGNOSTICS, rel)?;
        let (tx, rx) = bounded::<Tunables>(1);
        {
            let (store, rx2, n2) = (Arc::clone(&store), rx.clone(), node.clone());
            std::thread::Builder::new()
                .name("arm_tuner".into())
                .spawn(move || tuner(store, tx, rx2, n2))
                .map_err(|e| {
                    NodeError::Runtime(format!("cannot start the parameter thread: {e}"))
                })?;
        }
        log_info!(
            node.logger(),
            "{} up ({mode:?}, ts {ts} s): chain {root} -> {tip} of {urdf}, joints {joint_names:?}, sensor {sensor}, platform {platform}",
            node.fully_qualified_name()
        );
        Ok(ArmNode {
            drops: drop_table(&platform),
            clock: StepClock::from_secs(ts),
            mode,
            platform,
            stale_timeout: t.stale_timeout,
            kin,
            params,
            state: None,
            sensor_in_ee,
            joint_names,
            js_sub,
            wr_sub,
            tw_sub,
            comp_sub,
            ref_pub,
            pose_pub,
            tunables: rx,
            js: StepRing::default(),
            wr: StepRing::default(),
            tw: StepRing::default(),
            comp: StepRing::default(),
            team_rx: opts.receiver(),
            quiet_since: std::time::Instant::now(),
            opts,
            last: None,
            reported: (0, 0),
            drop_log: std::sync::atomic::AtomicI64::new(coop_runtime::logging::THROTTLE_INIT),
            diag_pub,
            last_diag: std::time::Instant::now(),
            last_js_wall: None,
            last_js_step: None,
            off_grid_run: 0,
            holding: None,
            node,
        })
    }

    /// Inputs dropped so far, per topic and reason (indices in [`drop`]).
    pub fn drops(&self) -> &DropTable {
        &self.drops
    }

    /// Loops until shutdown ([`spin_alone`] over [`Spin::spin_once`]).
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        spin_alone(&mut self, &node)
    }

    /// Realtime: no joint state/wrench for longer than `stale_timeout` (wall): the sim bridge holds this
    /// arm's last reference; say so (throttled) and in the diagnostics.
    fn check_silence(&mut self) {
        if self.mode != Mode::Realtime || self.last.is_none() {
            return;
        }
        if let Some(t) = self.last_js_wall {
            let age = t.elapsed().as_secs_f64();
            if age > self.stale_timeout {
                let why = format!("no joint_states/wrench for {age:.3} s (stale_timeout {} s): the last reference (step {}) is held", self.stale_timeout, self.last_step().unwrap_or(-1));
                log_throttle!(
                    self.node.logger(),
                    LogLevel::Warn,
                    Duration::from_secs(1),
                    "{why}"
                );
                self.holding = Some(why);
            }
        }
    }

    /// The 1 Hz DiagnosticArray: counters per topic and reason, holding or not.
    fn publish_diagnostics(&mut self) {
        self.last_diag = std::time::Instant::now();
        let last = self.last_step();
        let mut extra = vec![("last step".to_string(), last.unwrap_or(-1).to_string())];
        // the grasp estimator's state (options.rs, options_runtime.rs): what the converged flag of /{arm}/grasp_estimate means
        if let Some((phase, res_deg, res_m)) = self.opts.estimator_status() {
            extra.push(("grasp_estimation phase".into(), phase.name().into()));
            extra.push((
                "grasp_estimation resolution".into(),
                format!("{res_deg:.3} deg, {:.2} cm", res_m * 100.0),
            ));
        }
        let (level, message) = match &self.holding {
            Some(why) => (
                coop_msgs::diagnostic_msgs::DiagnosticStatus::WARN,
                format!("HOLDING: {why}"),
            ),
            None => diagnostics::running(&self.drops),
        };
        let msg = diagnostics::diagnostic_array(
            self.node.fully_qualified_name(),
            self.clock.stamp_of(last.unwrap_or(0)),
            level,
            message,
            &self.drops,
            extra,
        );
        if let Err(e) = self.diag_pub.publish(msg) {
            coop_runtime::log_error!(self.node.logger(), "diagnostics: {e}");
        }
    }

    /// Checks that a joint state is on this node's step grid (and, in lockstep, the next step or a resend).
    /// Err after OFF_GRID_LIMIT consecutive ones: this node's `ts` is not the sim bridge's.
    fn check_grid(&mut self, m: &JointState, k: i64) -> Result<bool, NodeError> {
        let ns = m.header.stamp.to_nanos();
        let off = !self.clock.on_grid(ns);
        let gap = self.mode == Mode::Lockstep && self.last_js_step.is_some_and(|l| k > l + 1);
        if !off && !gap {
            self.off_grid_run = 0;
            self.last_js_step = Some(self.last_js_step.map_or(k, |l| l.max(k)));
            return Ok(true);
        }
        self.drops.add(drop::JOINT_STATE_OFF_GRID);
        self.off_grid_run += 1;
        if self.off_grid_run >= OFF_GRID_LIMIT {
            let what = if off {
                format!(
                    "joint_states stamped {ns} ns are not multiples of ts = {} ns",
                    self.clock.ts_ns()
                )
            } else {
                format!(
                    "lockstep joint_states jump from step {} to step {k} (of ts = {} ns)",
                    self.last_js_step.unwrap_or(-1),
                    self.clock.ts_ns()
                )
            };
            return Err(NodeError::Config {
                param: "ts".into(),
                reason: format!("{what}, {OFF_GRID_LIMIT} times in a row: this node's ts differs from the sim bridge's (every node must use the same ts)"),
            });
        }
        Ok(false)
    }

    fn apply(&mut self, t: Tunables) {
        let p = &mut self.params;
        if !self.opts.estimating() {
            p.grasp = t.grasp; // with grasp estimation the estimate stays (options.rs)
        }
        p.n_arms = t.n_arms;
        p.object_mass = self.opts.options.compensation_mass(t.object_mass);
        self.opts.object_mass = t.object_mass;
        p.gravity_compensation = t.gravity_compensation;
        p.impedance = t.impedance;
        p.tool_mass = t.tool_mass;
        p.tool_com = t.tool_com;
        p.clik.kp = Vector6::repeat(t.ik_gain);
        p.clik.damping_max = t.ik_damping_max;
        p.clik.sigma_threshold = t.ik_sigma_threshold;
        p.clik.k_joint_limit = t.ik_nullspace_gain;
        self.stale_timeout = t.stale_timeout; // field copies only: nothing allocates here
    }

    fn last_step(&self) -> Option<i64> {
        self.last.as_ref().map(|c| c.step)
    }

    /// Republishes the cached outputs when a resend of the computed step arrives ([`StepClass`]); true
    /// if `k` is not new (already computed or in the past).
    fn old_step(&mut self, k: i64) -> Result<bool, NodeError> {
        match (StepClass::of(k, self.last_step()), &self.last) {
            (StepClass::Duplicate, Some(c)) => {
                self.ref_pub.publish_from(&c.reference)?;
                self.pose_pub.publish_from(&c.ee_pose)?;
                Ok(true)
            }
            (StepClass::Past, _) => {
                self.drops.add(drop::PAST_STEP);
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Fills `msg` (a loaned or cached message: every field is set, the frame id's capacity is
    /// reused) with the end-effector pose of `q` at step `k`.
    fn fill_ee_pose(&mut self, msg: &mut PoseStamped, k: i64, q: &[f64; ARM_DOF]) {
        let x = self.params.base_in_platform * self.kin.pose(&SVector::from(*q));
        msg.header.stamp = self.clock.stamp_of(k);
        msg.header.frame_id.clone_from(&self.platform);
        msg.pose = pose_msg(&x);
    }

    fn on_joint_state(&mut self, m: &JointState) -> Result<(), NodeError> {
        let k = self.clock.step_of_time(&m.header.stamp);
        let mut q = [0.0; ARM_DOF];
        if let Err(p) = parse_joint_state(m, &self.joint_names, &mut q) {
            match p {
                JointStateProblem::Length => self.drops.add(drop::JOINT_STATE_LENGTH),
                JointStateProblem::Names => self.drops.add(drop::JOINT_STATE_NAMES),
                JointStateProblem::NonFinite => self.drops.add(drop::JOINT_STATE_NON_FINITE),
            }
            return Ok(());
        }
        if !self.check_grid(m, k)? {
            return Ok(());
        }
        self.last_js_wall = Some(std::time::Instant::now());
        self.holding = None;
        if self.old_step(k)? {
            return Ok(());
        }
        self.js.insert(k, q);
        // x_i is FK of the measured q: published at once, so the coordinator need not wait for the step
        let mut pose = self.pose_pub.loan();
        self.fill_ee_pose(&mut pose, k, &q);
        self.pose_pub.publish(pose)?;
        Ok(())
    }

    fn on_wrench(&mut self, m: &WrenchStamped) -> Result<(), NodeError> {
        let k = self.clock.step_of_time(&m.header.stamp);
        let w = wrench6(m);
        if w.iter().any(|x| !x.is_finite()) {
            self.drops.add(drop::WRENCH_NON_FINITE);
            return Ok(());
        }
        if self.old_step(k)? {
            return Ok(());
        }
        self.wr.insert(k, w);
        Ok(())
    }

    fn on_twist(&mut self, m: &TwistStamped) {
        let v = twist6(m);
        if v.iter().any(|x| !x.is_finite()) {
            self.drops.add(drop::TWIST_NON_FINITE);
            return;
        }
        let k = self.clock.step_of_time(&m.header.stamp);
        let newest = match self.mode {
            Mode::Lockstep => self.last_step(),
            Mode::Realtime => self.tw.latest_step(),
        };
        if StepClass::of(k, newest) == StepClass::Past {
            self.drops.add(drop::TWIST_PAST_STEP);
            return;
        }
        self.tw.insert(k, v);
    }

    fn on_compensation(&mut self, m: &TwistStamped) {
        let v = twist6(m);
        if v.iter().any(|x| !x.is_finite()) {
            self.drops.add(drop::COMPENSATION_NON_FINITE);
            return;
        }
        let k = self.clock.step_of_time(&m.header.stamp);
        // step k uses ee_compensation(k-1): the bound is one step lower
        let newest = match self.mode {
            Mode::Lockstep => self.last_step().map(|l| l - 1),
            Mode::Realtime => self.comp.latest_step(),
        };
        if StepClass::of(k, newest) == StepClass::Past {
            self.drops.add(drop::COMPENSATION_PAST_STEP);
            return;
        }
        self.comp.insert(k, v);
    }

    /// Computes the next step whose inputs are complete. Returns true if a step was computed.
    fn try_compute(&mut self) -> Result<bool, NodeError> {
        let last = self.last_step();
        // the oldest not yet computed step with its joint state and wrench
        let mut k = match self.js.first_after(last) {
            Some(k) => k,
            None => return Ok(false),
        };
        if !self.wr.contains(k) {
            match self.mode {
                Mode::Lockstep => return Ok(false),
                Mode::Realtime => {
                    // realtime: the newest step with both
                    match (k..=k + 8)
                        .rev()
                        .find(|s| self.js.contains(*s) && self.wr.contains(*s))
                    {
                        Some(s) => k = s,
                        None => return Ok(false),
                    }
                }
            }
        }
        let q = self.js.get(k).expect("checked");
        let w = self.wr.get(k).expect("checked");
        let (twist, comp, hold) = match self.mode {
            Mode::Lockstep => {
                let tw = match self.tw.get(k) {
                    Some(t) => t,
                    None => return Ok(false),
                };
                let comp = if last.is_none() {
                    Vector6::zeros() // first step: no coordinator output yet (k = 0: zero)
                } else {
                    match self.comp.get(k - 1) {
                        Some(c) => c,
                        None => return Ok(false),
                    }
                };
                (tw, comp, None)
            }
            Mode::Realtime => {
                let age = |s: i64| (k - s) as f64 * self.clock.ts_ns() as f64 * 1e-9;
                let stale = self.stale_timeout;
                match (self.tw.latest(), self.comp.latest()) {
                    (None, _) => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some("no desired twist received yet".to_string()),
                    ),
                    (Some((st, _)), _) if age(st) > stale => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some(format!("desired twist is {:.3} s old", age(st))),
                    ),
                    (_, Some((sc, _))) if age(sc) > stale => (
                        Vector6::zeros(),
                        Vector6::zeros(),
                        Some(format!("compensation is {:.3} s old", age(sc))),
                    ),
                    (Some((_, t)), c) => (t, c.map_or(Vector6::zeros(), |c| c.1), None),
                }
            }
        };
        let team = self
            .opts
            .team_input(k, last.is_none(), self.mode == Mode::Lockstep);
        if team == crate::options_runtime::TeamInput::Wait {
            return Ok(false);
        }
        let qv = SVector::<f64, ARM_DOF>::from(q);
        if self.state.is_none() {
            self.state = Some(ArmState::new(&mut self.kin, qv)); // q_r(0) from the first joint state
        }
        let state = self.state.as_mut().expect("set above");
        let (pos, vel, acc) = match hold {
            Some(why) => {
                self.drops.add(drop::HELD_STEPS);
                log_throttle!(
                    self.node.logger(),
                    LogLevel::Warn,
                    Duration::from_secs(1),
                    "step {k}: holding the last reference: {why} (stale_timeout {} s)",
                    self.stale_timeout
                );
                (state.clik.q_r, SVector::zeros(), SVector::zeros())
            }
            None => {
                let inputs = ArmInputs {
                    q: qv,
                    wrench_sensor: w,
                    sensor_in_ee: self.sensor_in_ee,
                    object_twist: twist,
                    platform_compensation: comp,
                };
                let before = *state;
                let out = arm_step(&self.params, state, &mut self.kin, &inputs);
                let finite = out
                    .q_r
                    .iter()
                    .chain(out.q_r_dot.iter())
                    .chain(out.q_r_ddot.iter())
                    .all(|x| x.is_finite());
                if finite {
                    self.opts.after_step(
                        k,
                        team,
                        &mut self.params.grasp,
                        &mut state.x_d,
                        &out.wrench_ee,
                        &out.ee_pose.rotation,
                        &twist,
                        &self.params.gravity_base,
                    )?;
                    (out.q_r, out.q_r_dot, out.q_r_ddot)
                } else {
                    *state = before;
                    self.drops.add(drop::OUTPUT_NON_FINITE);
                    log_throttle!(
                        self.node.logger(),
                        LogLevel::Error,
                        Duration::from_secs(1),
                        "step {k}: arm_step gave a non-finite reference; holding"
                    );
                    (state.clik.q_r, SVector::zeros(), SVector::zeros())
                }
            }
        };
        // the cached outputs are rebuilt in place (capacities kept: no allocation after the first
        // step) and published as loaned copies
        let mut cached = self.last.take().unwrap_or_else(|| Cached {
            step: k,
            reference: JointTrajectory::default(),
            ee_pose: PoseStamped::default(),
        });
        cached.step = k;
        let reference = &mut cached.reference;
        reference.header.stamp = self.clock.stamp_of(k);
        reference.header.frame_id.clear();
        reference.joint_names.clone_from(&self.joint_names);
        reference.points.truncate(1);
        if reference.points.is_empty() {
            reference.points.push(JointTrajectoryPoint::default());
        }
        let point = &mut reference.points[0];
        point.positions.clear();
        point.positions.extend_from_slice(pos.as_slice());
        point.velocities.clear();
        point.velocities.extend_from_slice(vel.as_slice());
        point.accelerations.clear();
        point.accelerations.extend_from_slice(acc.as_slice());
        point.effort.clear();
        point.time_from_start = RosDuration { sec: 0, nanosec: 0 };
        let mut ee_pose = std::mem::take(&mut cached.ee_pose);
        self.fill_ee_pose(&mut ee_pose, k, &q);
        cached.ee_pose = ee_pose;
        let published = self.ref_pub.publish_from(&cached.reference);
        self.last = Some(cached);
        published?;
        Ok(true)
    }

    fn report_waiting(&self) {
        let next = self.js.first_after(self.last_step());
        if let Some(k) = next {
            let mut missing = vec![];
            if !self.wr.contains(k) {
                missing.push(format!("wrench({k})"));
            }
            if !self.tw.contains(k) {
                missing.push(format!("{}({k})", topics::OBJECT_DESIRED_TWIST));
            }
            if self.last.is_some() && !self.comp.contains(k - 1) {
                missing.push(format!(
                    "{}({})",
                    topics::ee_compensation(&self.platform),
                    k - 1
                ));
            }
            if self.mode == Mode::Lockstep && !missing.is_empty() {
                log_throttle!(
                    self.node.logger(),
                    LogLevel::Info,
                    Duration::from_secs(2),
                    "step {k}: waiting for {}",
                    missing.join(", ")
                );
            }
        }
    }

    fn report_drops(&mut self) {
        let d = &self.drops;
        let now = (d.total(), d.get(drop::OUTPUT_NON_FINITE));
        if now == self.reported {
            return;
        }
        let before = self.drop_log.load(std::sync::atomic::Ordering::Relaxed);
        self.node.logger().log_throttle(LogLevel::Warn, Duration::from_secs(1), &self.drop_log, file!(), line!(), || {
            format!(
                "dropped inputs so far: joint_states non-finite {}, wrong length {}, unknown/missing joint names {}; wrench non-finite {}; desired twist non-finite {}; compensation non-finite {}; non-finite outputs held {}",
                d.get(drop::JOINT_STATE_NON_FINITE),
                d.get(drop::JOINT_STATE_LENGTH),
                d.get(drop::JOINT_STATE_NAMES),
                d.get(drop::WRENCH_NON_FINITE),
                d.get(drop::TWIST_NON_FINITE),
                d.get(drop::COMPENSATION_NON_FINITE),
                d.get(drop::OUTPUT_NON_FINITE)
            )
        });
        if self.drop_log.load(std::sync::atomic::Ordering::Relaxed) != before {
            self.reported = now;
        }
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
                self.apply(t);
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
        self.report_drops();
        if busy {
            self.quiet_since = now;
        } else if now.duration_since(self.quiet_since) >= QUIET {
            self.report_waiting();
            self.check_silence();
            self.quiet_since = now;
        }
        if now.duration_since(self.last_diag) >= DIAG_PERIOD {
            self.publish_diagnostics();
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: Some((self.quiet_since + QUIET).min(self.last_diag + DIAG_PERIOD)),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        (1..=7).map(|i| format!("j{i}")).collect()
    }

    fn js(names: &[&str], pos: &[f64]) -> JointState {
        JointState {
            name: names.iter().map(|s| s.to_string()).collect(),
            position: pos.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn joint_states_are_mapped_by_name_and_checked() {
        let n = names();
        let mut q = [0.0; ARM_DOF];
        let order = ["j1", "j2", "j3", "j4", "j5", "j6", "j7"];
        parse_joint_state(
            &js(&order, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]),
            &n,
            &mut q,
        )
        .unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let shuffled = ["j7", "j1", "j2", "j3", "j4", "j5", "j6"];
        parse_joint_state(
            &js(&shuffled, &[7.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            &n,
            &mut q,
        )
        .unwrap();
        assert_eq!(q, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        assert_eq!(
            parse_joint_state(&js(&order[..6], &[0.0; 6]), &n, &mut q),
            Err(JointStateProblem::Length)
        );
        assert_eq!(
            parse_joint_state(&js(&order, &[0.0; 6]), &n, &mut q),
            Err(JointStateProblem::Length)
        );
        let unknown = ["j1", "j2", "x", "j4", "j5", "j6", "j7"];
        assert_eq!(
            parse_joint_state(&js(&unknown, &[0.0; 7]), &n, &mut q),
            Err(JointStateProblem::Names)
        );
        let mut bad = [0.0; 7];
        bad[4] = f64::INFINITY;
        assert_eq!(
            parse_joint_state(&js(&order, &bad), &n, &mut q),
            Err(JointStateProblem::NonFinite)
        );
    }
}

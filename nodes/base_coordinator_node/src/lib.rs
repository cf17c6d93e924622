//! # coop_base_coordinator_node: one platform's coordinator (paper section III-B)
//!
//! Reads the end-effector poses `x_i, x_j` of its two arms (platform frame, `/{arm}/ee_pose`), evaluates
//! the base potential (31) with `coop_control::base`, publishes the gradient descent (32) as
//! `/{platform}/cmd_vel` (TwistStamped in the platform frame, stamped with the step) and the compensation
//! (33) `Delta xdot_b = -xdot_k,b` as `/{platform}/ee_compensation` (platform axes, at the platform origin).
//!
//! Lockstep: step k is computed once when both ee_pose(k) are there; a resend of an ee_pose of the
//! computed step republishes the cached outputs; past steps are dropped, future ones buffered. Realtime:
//! the same pairing by step (every step for which both poses arrive). Gains and offsets are scalar
//! parameters read lock-free every step (`ros2 param set` takes effect at the next step).
//!
//! A STOPPED `/team/status` starts a controlled stop ([`stop`]): from the status's step the last cmd_vel
//! ramps down to zero within `stop.linear_deceleration` / `stop.angular_deceleration`, then stays zero
//! until a RUNNING status (a resume). Fail safe (`coop_lockstep::liveness`): the same stop begins on
//! its own when the team status (the supervisor's heartbeat) or an arm's ee_pose is silent for
//! `silence_timeout`; in realtime, when no pose drives the loop any more during a stop, the ramp goes
//! on by wall time, so the platform is commanded to rest even when the arms or the hardware are gone.
//! That ramp publishes cmd_vel only, no compensation (33): with one arm silent (held by its hardware, it
//! moves with the platform), the other arm's compensation goes stale and it holds its reference too, so the
//! two move together instead of squeezing the object between them (a killed arm's stop raised the true
//! internal force by up to 0.8 N while the ramp revived the live arm's compensation; with cmd_vel only, 0).

pub mod parameters;
#[rustfmt::skip]
pub mod parameters_generated;
pub mod stop;

use std::time::{Duration, Instant};

use coop_control::base::{ee_compensation, platform_velocity, BasePotential};
use coop_graph::topics;
use coop_lockstep::liveness::{silence_timeout, Liveness};
use coop_lockstep::{diagnostics, DropTable, Mode, StepClass, StepClock, StepRing};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{PoseStamped, Twist, TwistStamped, Vector3 as V3};
use coop_msgs::msg::TeamStatus;
use coop_runtime::params::ParamCell;
use coop_runtime::{
    log_info, log_throttle, log_warn, qos, LogLevel, NodeHandle, Publisher, Spin, Subscription,
    Turn,
};
use nalgebra::{Vector3, Vector6};
pub use parameters::declare;
use stop::{PlatformStop, StopCause, WALL_RAMP_AFTER, WALL_RAMP_PERIOD};

pub const DEFAULT_NAME: &str = "base_coordinator";

/// Start-up or run-time failure of the node (exit code 2 for configuration errors, 1 otherwise).
pub use coop_runtime::NodeError;

struct Cells {
    c: [ParamCell<f64>; 8],
}

impl Cells {
    fn potential(&self) -> BasePotential {
        let g = |i: usize| self.c[i].get();
        BasePotential {
            c_x: g(0),
            c_y: g(1),
            c_phi: g(2),
            d_x: g(3),
            d_y: g(4),
            d_phi: g(5),
            max_linear: g(6),
            max_angular: g(7),
        }
    }
}

/// Steps of each arm's pose ring.
const RING: usize = 8;

/// The coordinator component.
pub struct BaseCoordinatorNode {
    node: NodeHandle,
    clock: StepClock,
    platform: String,
    arms: [String; 2],
    cells: Cells,
    subs: [Subscription<PoseStamped>; 2],
    cmd_pub: Publisher<TwistStamped>,
    comp_pub: Publisher<TwistStamped>,
    /// Per-step poses of each arm (left, right).
    rings: [StepRing<Vector3<f64>, RING>; 2],
    last: Option<(i64, TwistStamped, TwistStamped)>,
    /// The outputs of the step before `last` (resent with it: the sim bridge waits for cmd_vel(k-1) at
    /// step k, and the arms use ee_compensation(k-1)); its buffers are reused for the next step.
    previous: Option<(i64, TwistStamped, TwistStamped)>,
    /// Per arm side: non-finite poses (in the total), poses of a step older than the computed one
    /// (aside); indices [`Self::non_finite`], [`Self::past_step`].
    drops: DropTable,
    diag_pub: Publisher<coop_msgs::diagnostic_msgs::DiagnosticArray>,
    last_diag: std::time::Instant,
    status: Subscription<TeamStatus>,
    /// Deceleration bounds of a controlled stop (m/s^2, rad/s^2).
    stop_deceleration: (f64, f64),
    /// The controlled stop (a STOPPED team status, or the fail safe). None while the team runs.
    stop: Option<PlatformStop>,
    mode: Mode,
    /// When the team status was last heard (fail safe: the supervisor's heartbeat).
    status_live: Liveness,
    /// When each arm's ee_pose was last heard (left, right).
    pose_live: [Liveness; 2],
    /// Realtime: when the wall-clock ramp last published (a stop without poses).
    last_wall_publish: Option<Instant>,
    /// When a step was last computed from both arms' poses (the loop's last output).
    last_computed: Option<Instant>,
}

/// Topic of the diagnostics (diagnostic_msgs/msg/DiagnosticArray, 1 Hz wall clock).
pub const DIAGNOSTICS: &str = coop_graph::topics::DIAGNOSTICS;

/// Fills `msg` (a cached message: the frame id's capacity is reused) with `v` at `stamp`.
fn fill_twist(msg: &mut TwistStamped, stamp: Time, frame: &str, v: &Vector6<f64>) {
    msg.header.stamp = stamp;
    msg.header.frame_id.clear();
    msg.header.frame_id.push_str(frame);
    msg.twist = Twist {
        linear: V3 {
            x: v[0],
            y: v[1],
            z: v[2],
        },
        angular: V3 {
            x: v[3],
            y: v[4],
            z: v[5],
        },
    };
}

/// Period of the diagnostics.
const DIAG_PERIOD: Duration = Duration::from_secs(1);

impl Spin for BaseCoordinatorNode {
    type Error = NodeError;

    /// Takes one pose of each arm (left, right) and computes every complete step, until both
    /// queues are empty; the 1 Hz diagnostics.
    fn spin_once(&mut self, now: std::time::Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        while let Some(m) = self.status.try_recv() {
            self.status_live.heard(now);
            self.on_status(&m);
            self.status.recycle(m);
            busy = true;
        }
        loop {
            let mut got = false;
            for side in 0..2 {
                if let Some(m) = self.subs[side].try_recv() {
                    self.pose_live[side].heard(now);
                    let r = self.on_pose(side, &m);
                    self.subs[side].recycle(m); // back to the topic's pool
                    r?;
                    got = true;
                }
            }
            if !got {
                break;
            }
            busy = true;
            while self.try_compute()? {}
        }
        if now.duration_since(self.last_diag) >= DIAG_PERIOD {
            self.publish_diagnostics();
        }
        let wake = self.fail_safe(now)?;
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: Some((self.last_diag + DIAG_PERIOD).min(wake)),
            }
        })
    }
}

impl BaseCoordinatorNode {
    pub fn new(node: NodeHandle) -> Result<Self, NodeError> {
        let st = parameters::Params::from_store(node.params())?;
        let ts = st.ts;
        let platform = st.platform.clone();
        let arms = match st.arms.as_slice() {
            [l, r] => [l.clone(), r.clone()],
            o => {
                return Err(NodeError::Config {
                    param: "arms".into(),
                    reason: format!("need [left, right], got {o:?}"),
                })
            }
        };
        let cell = |n: &str| node.param::<f64>(n);
        let cells = Cells {
            c: [
                cell("c_x")?,
                cell("c_y")?,
                cell("c_phi")?,
                cell("d_x")?,
                cell("d_y")?,
                cell("d_phi")?,
                cell("max_linear_speed")?,
                cell("max_angular_speed")?,
            ],
        };
        let rel = qos::reliable_state();
        let subs = [
            node.subscription::<PoseStamped>(&topics::ee_pose(&arms[0]), rel.clone())?,
            node.subscription::<PoseStamped>(&topics::ee_pose(&arms[1]), rel.clone())?,
        ];
        let cmd_pub = node.publisher::<TwistStamped>(&topics::cmd_vel(&platform), rel.clone())?;
        let comp_pub =
            node.publisher::<TwistStamped>(&topics::ee_compensation(&platform), rel.clone())?;
        let diag_pub =
            node.publisher::<coop_msgs::diagnostic_msgs::DiagnosticArray>(DIAGNOSTICS, rel)?;
        let status = node.subscription::<TeamStatus>(topics::TEAM_STATUS, qos::latched())?;
        let mode = Mode::parse(&st.mode).map_err(|reason| NodeError::Config {
            param: "mode".into(),
            reason,
        })?;
        let bound = silence_timeout(mode, st.silence_timeout);
        let stop_deceleration = (st.stop.linear_deceleration, st.stop.angular_deceleration);
        log_info!(
            node.logger(),
            "{} up: {} + {} -> {}, {}",
            node.fully_qualified_name(),
            subs[0].topic(),
            subs[1].topic(),
            cmd_pub.topic(),
            comp_pub.topic()
        );
        let mut drops = DropTable::with_capacity(4);
        for a in &arms {
            let t = topics::ee_pose(a);
            drops.register(&t, "non-finite");
            drops.register_aside(&t, "past step");
        }
        Ok(BaseCoordinatorNode {
            clock: StepClock::from_secs(ts),
            platform,
            arms,
            cells,
            subs,
            cmd_pub,
            comp_pub,
            rings: [StepRing::default(), StepRing::default()],
            last: None,
            previous: None,
            drops,
            diag_pub,
            last_diag: std::time::Instant::now(),
            status,
            stop_deceleration,
            stop: None,
            mode,
            status_live: Liveness::new(bound),
            pose_live: [Liveness::new(bound); 2],
            last_wall_publish: None,
            last_computed: None,
            node,
        })
    }

    /// Loops until shutdown ([`coop_runtime::spin_alone`] over [`Spin::spin_once`]).
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        coop_runtime::spin_alone(&mut self, &node)
    }

    /// Dropped inputs per topic and reason.
    pub fn drops(&self) -> &DropTable {
        &self.drops
    }

    /// Counter of the non-finite poses of arm `side`.
    fn non_finite(side: usize) -> usize {
        2 * side
    }

    /// Counter of the poses of arm `side` older than the computed step.
    fn past_step(side: usize) -> usize {
        2 * side + 1
    }

    /// The 1 Hz DiagnosticArray: dropped inputs per topic and reason.
    fn publish_diagnostics(&mut self) {
        self.last_diag = std::time::Instant::now();
        let last = self.last.as_ref().map(|c| c.0);
        let (level, message) = diagnostics::running(&self.drops);
        let msg = diagnostics::diagnostic_array(
            self.node.fully_qualified_name(),
            self.clock.stamp_of(last.unwrap_or(0)),
            level,
            message,
            &self.drops,
            [("last step".to_string(), last.unwrap_or(-1).to_string())],
        );
        if let Err(e) = self.diag_pub.publish(msg) {
            coop_runtime::log_error!(self.node.logger(), "diagnostics: {e}");
        }
    }

    fn on_pose(&mut self, side: usize, m: &PoseStamped) -> Result<(), NodeError> {
        let k = self.clock.step_of_time(&m.header.stamp);
        let p = Vector3::new(m.pose.position.x, m.pose.position.y, m.pose.position.z);
        let o = &m.pose.orientation;
        if p.iter().any(|x| !x.is_finite()) || ![o.x, o.y, o.z, o.w].iter().all(|x| x.is_finite()) {
            self.drops.add(Self::non_finite(side));
            log_throttle!(
                self.node.logger(),
                LogLevel::Warn,
                Duration::from_secs(1),
                "dropped {} non-finite ee_pose message(s) (last from {})",
                self.drops.total(),
                self.arms[side]
            );
            return Ok(());
        }
        if m.header.frame_id != self.platform {
            log_throttle!(
                self.node.logger(),
                LogLevel::Warn,
                Duration::from_secs(5),
                "ee_pose of {} is in frame '{}', expected '{}' (used as is)",
                self.arms[side],
                m.header.frame_id,
                self.platform
            );
        }
        match (
            StepClass::of(k, self.last.as_ref().map(|c| c.0)),
            &self.last,
        ) {
            (StepClass::Duplicate, Some((k, cmd, comp))) => {
                // a resend of the computed step k: the outputs of k-1 and k again. The sim bridge's
                // step k waits for cmd_vel(k-1): a lost one would otherwise never come again
                if let Some((_, pc, pcomp)) = self.previous.as_ref().filter(|p| p.0 == k - 1) {
                    self.cmd_pub.publish_from(pc)?;
                    self.comp_pub.publish_from(pcomp)?;
                }
                self.cmd_pub.publish_from(cmd)?;
                self.comp_pub.publish_from(comp)?;
                return Ok(());
            }
            (StepClass::Past, _) => {
                self.drops.add(Self::past_step(side));
                return Ok(());
            }
            _ => {}
        }
        self.rings[side].insert(k, p);
        Ok(())
    }

    /// A team status: STOPPED starts a controlled stop of the platform (its last cmd_vel ramps down to
    /// zero within the deceleration bounds, from the status's step on, then zero); RUNNING (a resume)
    /// ends it.
    fn on_status(&mut self, m: &TeamStatus) {
        if m.state == TeamStatus::STOPPED && self.stop.is_none() {
            let k = self.clock.step_of_time(&m.header.stamp);
            self.begin_stop(StopCause::TeamStopped(m.reason.clone()), k);
        } else if m.state == TeamStatus::RUNNING && self.stop.is_some() {
            self.stop = None;
            self.last_wall_publish = None;
            log_info!(self.node.logger(), "team RUNNING again: cmd_vel from (32)");
        }
    }

    /// Starts the controlled stop from step `k`, ramping down the last commanded velocity.
    fn begin_stop(&mut self, cause: StopCause, k: i64) {
        let u0 = self.last.as_ref().map_or(Vector3::zeros(), |(_, c, _)| {
            Vector3::new(c.twist.linear.x, c.twist.linear.y, c.twist.angular.z)
        });
        let s = PlatformStop::begin(cause, k, u0, self.stop_deceleration, Instant::now());
        let text = format!(
            "{}: cmd_vel ({:.4}, {:.4}, {:.4}) ramps to zero from step {k} in {:.3} s",
            s.cause, u0.x, u0.y, u0.z, s.duration
        );
        match s.cause {
            StopCause::TeamStopped(_) => log_info!(self.node.logger(), "{text}"),
            _ => log_warn!(self.node.logger(), "{text}"),
        }
        self.stop = Some(s);
    }

    /// The fail safe, every turn: a silent team status or a silent arm starts the stop; during a stop
    /// without poses, realtime ramps by wall time (lockstep, once the poses and the team status are
    /// silent for the bound: zero at once). Returns when it must look again.
    fn fail_safe(&mut self, now: Instant) -> Result<Instant, NodeError> {
        let next = self.last.as_ref().map_or(0, |c| c.0 + 1);
        if self.stop.is_none() {
            let cause = if let Some(d) = self.status_live.silent_for(now) {
                Some(StopCause::StatusSilent(d))
            } else {
                (0..2).find_map(|side| {
                    self.pose_live[side]
                        .silent_for(now)
                        .map(|d| StopCause::PoseSilent(self.arms[side].clone(), d))
                })
            };
            match cause {
                Some(c) => self.begin_stop(c, next),
                None => {
                    let deadlines = [
                        self.status_live.deadline(),
                        self.pose_live[0].deadline(),
                        self.pose_live[1].deadline(),
                    ];
                    let far = now + Duration::from_secs(3600);
                    return Ok(deadlines
                        .into_iter()
                        .flatten()
                        .map(|d| d + Duration::from_millis(1))
                        .fold(far, Instant::min));
                }
            }
        }
        let ts = self.clock.ts_ns() as f64 * 1e-9;
        let Some(stop) = self.stop.as_ref() else {
            return Ok(now + Duration::from_secs(3600));
        };
        // the loop is quiet when no step was computed (a pose of either arm missing) since the stop began
        let quiet = now.saturating_duration_since(
            self.last_computed.map_or(stop.since, |t| t.max(stop.since)),
        );
        let loop_broken = match self.mode {
            Mode::Realtime => quiet >= WALL_RAMP_AFTER,
            // lockstep: a frozen world (a hold) sends no poses either; only with the supervisor gone too
            // (the hardware and its supervisor dead: nothing can resume) is the platform commanded to rest
            Mode::Lockstep => {
                quiet > self.status_live.timeout() && self.status_live.silent_for(now).is_some()
            }
        };
        let last_zero = self
            .last
            .as_ref()
            .is_some_and(|(_, c, _)| c.twist == Twist::default());
        if !loop_broken || (last_zero && self.last_wall_publish.is_some()) {
            return Ok(now + WALL_RAMP_PERIOD);
        }
        if self
            .last_wall_publish
            .is_some_and(|t| now.saturating_duration_since(t) < WALL_RAMP_PERIOD)
        {
            return Ok(now + WALL_RAMP_PERIOD);
        }
        let k = match self.mode {
            Mode::Realtime => stop.wall_step(now, ts).max(next),
            // lockstep: the world is not stepping; the platform is commanded to rest at once
            Mode::Lockstep => next.max(stop.from_step + (stop.duration / ts).ceil() as i64),
        };
        let u = stop.velocity(k, ts);
        self.publish_velocity(k, &u, false)?;
        self.last_wall_publish = Some(now);
        Ok(now + WALL_RAMP_PERIOD)
    }

    /// The platform velocity of step `k`: the gradient descent (32), or during a controlled stop the
    /// ramp of the last velocity down to zero.
    fn velocity(&self, k: i64, pl: &Vector3<f64>, pr: &Vector3<f64>) -> Vector3<f64> {
        match &self.stop {
            Some(s) if k >= s.from_step => s.velocity(k, self.clock.ts_ns() as f64 * 1e-9),
            _ => platform_velocity(&self.cells.potential(), pl, pr),
        }
    }

    /// Publishes `u` (vx, vy, wz) as cmd_vel and, with `compensation`, its compensation (33) for step `k`,
    /// and caches them.
    fn publish_velocity(
        &mut self,
        k: i64,
        u: &Vector3<f64>,
        compensation: bool,
    ) -> Result<(), NodeError> {
        let stamp = self.clock.stamp_of(k);
        // the outputs of the step before become `previous`; the older buffers are rebuilt in place
        // for this step and published as loaned copies
        let before = self.last.take();
        let (_, mut cmd, mut comp) = self.previous.take().unwrap_or_default();
        self.previous = before;
        fill_twist(
            &mut cmd,
            stamp.clone(),
            &self.platform,
            &Vector6::new(u.x, u.y, 0.0, 0.0, 0.0, u.z),
        );
        fill_twist(&mut comp, stamp, &self.platform, &ee_compensation(u));
        let published = self.cmd_pub.publish_from(&cmd).and_then(|()| {
            if compensation {
                self.comp_pub.publish_from(&comp)
            } else {
                Ok(())
            }
        });
        self.last = Some((k, cmd, comp));
        published?;
        Ok(())
    }

    fn try_compute(&mut self) -> Result<bool, NodeError> {
        let last = self.last.as_ref().map(|c| c.0);
        let k = match self.rings[0]
            .steps()
            .filter(|k| last.is_none_or(|l| *k > l) && self.rings[1].contains(*k))
            .min()
        {
            Some(k) => k,
            None => return Ok(false),
        };
        // lockstep: every step in turn (the sim bridge's step k+1 waits for this step's cmd_vel): a step
        // whose pose was lost waits for the arms' resend instead of being skipped by a newer one;
        // realtime: the newest complete step supersedes an incomplete older one
        if self.mode == Mode::Lockstep && last.is_some_and(|l| k != l + 1) {
            return Ok(false);
        }
        let (pl, pr) = (
            self.rings[0].get(k).expect("checked"),
            self.rings[1].get(k).expect("checked"),
        );
        let u = self.velocity(k, &pl, &pr);
        self.publish_velocity(k, &u, true)?;
        self.last_computed = Some(Instant::now());
        Ok(true)
    }
}

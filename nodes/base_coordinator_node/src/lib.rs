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
//! A STOPPED `/team/status` starts a controlled stop: from the status's step the last cmd_vel ramps
//! down to zero within `stop.linear_deceleration` / `stop.angular_deceleration`, then stays zero until
//! a RUNNING status (a resume).

use std::time::Duration;

use coop_control::base::{ee_compensation, platform_velocity, BasePotential};
use coop_control::controlled_stop::{
    stop_duration, stop_rate, DEFAULT_ANGULAR_DECELERATION, DEFAULT_LINEAR_DECELERATION,
};
use coop_graph::topics;
use coop_lockstep::{diagnostics, DropTable, Mode, StepClass, StepClock, StepRing};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{PoseStamped, Twist, TwistStamped, Vector3 as V3};
use coop_msgs::msg::TeamStatus;
use coop_runtime::params::{Param, ParamCell, ParamView};
use coop_runtime::{
    log_info, log_throttle, qos, LogLevel, NodeBuilder, NodeHandle, Publisher, Spin, Subscription,
    Turn,
};
use nalgebra::{Vector3, Vector6};

pub const DEFAULT_NAME: &str = "base_coordinator";

/// Start-up or run-time failure.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("parameter '{param}': {reason}")]
    Config { param: String, reason: String },
    #[error("{0}")]
    Runtime(String),
}

impl From<coop_runtime::RuntimeError> for NodeError {
    fn from(e: coop_runtime::RuntimeError) -> Self {
        NodeError::Runtime(e.to_string())
    }
}

impl NodeError {
    pub fn exit_code(&self) -> u8 {
        match self {
            NodeError::Config { .. } => 2,
            NodeError::Runtime(_) => 1,
        }
    }
}

fn check(v: &ParamView<'_>) -> Result<(), String> {
    Mode::parse(v.str("mode").unwrap_or(""))?;
    match v.get("arms") {
        Some(coop_runtime::params::ParamValue::StringArray(a))
            if a.len() == 2 && a.iter().all(|s| !s.is_empty()) && a[0] != a[1] => {}
        o => {
            return Err(format!(
                "arms must name two different arm namespaces [left, right], got {o:?}"
            ))
        }
    }
    for n in [
        "c_x",
        "c_y",
        "c_phi",
        "d_x",
        "d_y",
        "d_phi",
        "max_linear_speed",
        "max_angular_speed",
    ] {
        let x = v.f64(n).ok_or_else(|| format!("{n} missing"))?;
        if !x.is_finite() {
            return Err(format!("{n} must be finite, got {x}"));
        }
    }
    Ok(())
}

/// Declares every parameter and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    let p = BasePotential::paper();
    b.declare(
        Param::string("mode", "lockstep")
            .read_only()
            .description("lockstep | realtime"),
    )
    .declare(
        Param::f64("ts", 0.001)
            .range(1e-5, 0.1, 0.0)
            .read_only()
            .description("Sample time Ts [s]"),
    )
    .declare(
        Param::string("platform", "platform1")
            .read_only()
            .description("Platform namespace (cmd_vel, ee_compensation, frame id)"),
    )
    .declare(
        Param::string_array("arms", &["arm1", "arm2"])
            .read_only()
            .description("[left, right] arm namespaces (left: +y of the platform)"),
    )
    .declare(
        Param::f64("c_x", p.c_x)
            .range(0.0, 1e3, 0.0)
            .description("Gain c_x of (31) [1/s / 2]"),
    )
    .declare(
        Param::f64("c_y", p.c_y)
            .range(0.0, 1e3, 0.0)
            .description("Gain c_y of (31)"),
    )
    .declare(
        Param::f64("c_phi", p.c_phi)
            .range(0.0, 1e3, 0.0)
            .description("Gain c_phi of (31)"),
    )
    .declare(
        Param::f64("d_x", p.d_x)
            .range(-10.0, 10.0, 0.0)
            .description("Desired offset d_x of the platform behind the EE centre [m]"),
    )
    .declare(
        Param::f64("d_y", p.d_y)
            .range(-10.0, 10.0, 0.0)
            .description("Desired offset d_y [m]"),
    )
    .declare(
        Param::f64("d_phi", p.d_phi)
            .range(-3.2, 3.2, 0.0)
            .description("Desired heading offset d_phi [rad]"),
    )
    .declare(
        Param::f64("max_linear_speed", p.max_linear)
            .range(0.0, 10.0, 0.0)
            .description("Saturation of |(v_x, v_y)| [m/s]"),
    )
    .declare(
        Param::f64("max_angular_speed", p.max_angular)
            .range(0.0, 10.0, 0.0)
            .description("Saturation of |omega_z| [rad/s]"),
    )
    .declare(
        Param::f64("stop.linear_deceleration", DEFAULT_LINEAR_DECELERATION)
            .range(1e-3, 10.0, 0.0)
            .read_only()
            .description("Controlled stop (team STOPPED): deceleration bound of the platform's cmd_vel to zero [m/s^2]"),
    )
    .declare(
        Param::f64("stop.angular_deceleration", DEFAULT_ANGULAR_DECELERATION)
            .range(1e-3, 20.0, 0.0)
            .read_only()
            .description("Controlled stop: deceleration bound of omega_z [rad/s^2]"),
    )
    .validator(check)
}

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
    /// Per arm side: non-finite poses (in the total), poses of a step older than the computed one
    /// (aside); indices [`Self::non_finite`], [`Self::past_step`].
    drops: DropTable,
    diag_pub: Publisher<coop_msgs::diagnostic_msgs::DiagnosticArray>,
    last_diag: std::time::Instant,
    status: Subscription<TeamStatus>,
    /// Deceleration bounds of a controlled stop (m/s^2, rad/s^2).
    stop_deceleration: (f64, f64),
    /// The controlled stop after a STOPPED team status: (first step, cmd_vel (vx, vy, wz) it ramps
    /// down from, duration s). None while the team runs.
    stop: Option<(i64, Vector3<f64>, f64)>,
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
            self.on_status(&m);
            self.status.recycle(m);
            busy = true;
        }
        loop {
            let mut got = false;
            for side in 0..2 {
                if let Some(m) = self.subs[side].try_recv() {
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
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: Some(self.last_diag + DIAG_PERIOD),
            }
        })
    }
}

impl BaseCoordinatorNode {
    pub fn new(node: NodeHandle) -> Result<Self, NodeError> {
        let st = node.params().clone();
        let ts = st.get_f64("ts").unwrap_or(0.001);
        let platform = st.get_string("platform").unwrap_or_default();
        let arms = match st.get("arms") {
            Some(coop_runtime::params::ParamValue::StringArray(a)) if a.len() == 2 => {
                [a[0].clone(), a[1].clone()]
            }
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
        let stop_deceleration = (
            st.get_f64("stop.linear_deceleration")
                .unwrap_or(DEFAULT_LINEAR_DECELERATION),
            st.get_f64("stop.angular_deceleration")
                .unwrap_or(DEFAULT_ANGULAR_DECELERATION),
        );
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
            drops,
            diag_pub,
            last_diag: std::time::Instant::now(),
            status,
            stop_deceleration,
            stop: None,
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
            (StepClass::Duplicate, Some((_, cmd, comp))) => {
                // a resend of the computed step: the cached outputs again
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
            let u0 = self.last.as_ref().map_or(Vector3::zeros(), |(_, c, _)| {
                Vector3::new(c.twist.linear.x, c.twist.linear.y, c.twist.angular.z)
            });
            let (lin, ang) = self.stop_deceleration;
            let t = stop_duration(u0.xy().norm(), u0.z, lin, ang);
            self.stop = Some((k, u0, t));
            log_info!(
                self.node.logger(),
                "team STOPPED ({}): cmd_vel ({:.4}, {:.4}, {:.4}) ramps to zero from step {k} in {t:.3} s",
                m.reason,
                u0.x,
                u0.y,
                u0.z
            );
        } else if m.state == TeamStatus::RUNNING && self.stop.is_some() {
            self.stop = None;
            log_info!(self.node.logger(), "team RUNNING again: cmd_vel from (32)");
        }
    }

    /// The platform velocity of step `k`: the gradient descent (32), or during a controlled stop the
    /// ramp of the last velocity down to zero.
    fn velocity(&self, k: i64, pl: &Vector3<f64>, pr: &Vector3<f64>) -> Vector3<f64> {
        match self.stop {
            Some((s, u0, t)) if k >= s => {
                u0 * stop_rate((k - s) as f64 * self.clock.ts_ns() as f64 * 1e-9, t)
            }
            _ => platform_velocity(&self.cells.potential(), pl, pr),
        }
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
        let (pl, pr) = (
            self.rings[0].get(k).expect("checked"),
            self.rings[1].get(k).expect("checked"),
        );
        let u = self.velocity(k, &pl, &pr);
        let stamp = self.clock.stamp_of(k);
        // the cached outputs are rebuilt in place and published as loaned copies
        let (_, mut cmd, mut comp) = self.last.take().unwrap_or_default();
        fill_twist(
            &mut cmd,
            stamp.clone(),
            &self.platform,
            &Vector6::new(u.x, u.y, 0.0, 0.0, 0.0, u.z),
        );
        fill_twist(&mut comp, stamp, &self.platform, &ee_compensation(&u));
        let published = self
            .cmd_pub
            .publish_from(&cmd)
            .and_then(|()| self.comp_pub.publish_from(&comp));
        self.last = Some((k, cmd, comp));
        published?;
        Ok(true)
    }
}

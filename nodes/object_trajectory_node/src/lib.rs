//! # coop_object_trajectory_node: the desired object motion x_obj,d(t) (paper section IV-B)
//!
//! On `/clock(t_k)` it publishes `/object/desired_pose` (world frame) and `/object/desired_twist` (the
//! object **body** twist, object frame: the input of (5)) for step k (if not yet sent) and for step k+1,
//! so the arms of step k+1 never wait on it. Until `/team/status` says RUNNING it holds the start pose
//! with zero twist; the header stamp of the first RUNNING status is the start time `t_s`, and
//! `desired(k) = trajectory(t_k - t_s)` for `t_k >= t_s`. After the end of the path it holds the last
//! pose with zero twist; on HOLDING / STOPPED after the start it makes a controlled stop
//! ([`coop_control::controlled_stop`]): the object decelerates along its path within
//! `stop.linear_deceleration` / `stop.angular_deceleration` to rest, then holds. Kinds: `figure_eight` (the paper's),
//! `line`, `waypoints` (`coop_control::trajectory`). Everything published is a function of the step and
//! `t_s` only (no wall clock).

use coop_control::controlled_stop::ControlledStop;
use coop_control::trajectory::{
    FigureEight, Hold, RotatingArc, StraightLine, Trajectory, TrajectorySample, WaypointPath,
};
use coop_graph::{frames, topics};
use coop_lockstep::{Mode, StepClass, StepClock};
use coop_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion as QuatMsg, Twist, TwistStamped, Vector3 as V3,
};
use coop_msgs::msg::TeamStatus;
use coop_msgs::rosgraph_msgs::Clock;
use coop_runtime::params::{Param, ParamStore, ParamValue, ParamView};
use coop_runtime::{
    log_info, log_warn, qos, NodeBuilder, NodeHandle, Publisher, Spin, Subscription, Turn,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};

pub const DEFAULT_NAME: &str = "object_trajectory";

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

/// Parameter values from the validator's view or the committed store.
pub trait Source {
    fn value(&self, n: &str) -> Option<ParamValue>;
}
impl Source for ParamView<'_> {
    fn value(&self, n: &str) -> Option<ParamValue> {
        self.get(n).cloned()
    }
}
impl Source for ParamStore {
    fn value(&self, n: &str) -> Option<ParamValue> {
        self.get(n)
    }
}

fn num(s: &dyn Source, n: &str) -> Result<f64, String> {
    match s.value(n) {
        Some(ParamValue::Double(x)) if x.is_finite() => Ok(x),
        o => Err(format!(
            "parameter '{n}' must be a finite double, got {o:?}"
        )),
    }
}

fn nums(s: &dyn Source, n: &str, len: Option<usize>) -> Result<Vec<f64>, String> {
    match s.value(n) {
        Some(ParamValue::DoubleArray(v))
            if v.iter().all(|x| x.is_finite()) && len.is_none_or(|l| v.len() == l) =>
        {
            Ok(v)
        }
        o => Err(format!(
            "parameter '{n}' must be {} finite doubles, got {o:?}",
            len.map_or("a list of".to_string(), |l| l.to_string())
        )),
    }
}

fn string(s: &dyn Source, n: &str) -> String {
    match s.value(n) {
        Some(ParamValue::String(v)) => v,
        _ => String::new(),
    }
}

/// The trajectory the parameters describe (errors name the parameter and the reason).
pub fn build_trajectory(s: &dyn Source) -> Result<Box<dyn Trajectory + Send>, String> {
    let p0 = nums(s, "start.position", Some(3))?;
    let start = Isometry3::from_parts(
        Translation3::new(p0[0], p0[1], p0[2]),
        UnitQuaternion::identity(),
    );
    let kind = string(s, "kind");
    let e = |k: &str, r: coop_control::ControlError| format!("kind '{k}': {r}");
    match kind.as_str() {
        "figure_eight" => {
            let t = FigureEight::new(
                start,
                num(s, "figure_eight.diameter")?,
                num(s, "figure_eight.period")?,
                num(s, "figure_eight.ramp")?,
            )
            .map_err(|r| e("figure_eight", r))?;
            Ok(Box::new(t))
        }
        "line" => {
            let d = Vector3::from_vec(nums(s, "line.direction", Some(3))?);
            let len = num(s, "line.length")?;
            if d.norm() < 1e-9 {
                return Err("parameter 'line.direction' must not be zero".into());
            }
            if len <= 0.0 {
                return Err(format!("parameter 'line.length' must be > 0, got {len}"));
            }
            let goal = Isometry3::from_parts(
                Translation3::from(start.translation.vector + d.normalize() * len),
                start.rotation,
            );
            let t = StraightLine::new(
                start,
                goal,
                num(s, "line.speed")?,
                num(s, "line.accel")?,
                1.0,
                1.0,
            )
            .map_err(|r| e("line", r))?;
            Ok(Box::new(t))
        }
        "waypoints" => {
            let pts = nums(s, "waypoints.points", None)?;
            if pts.is_empty() || pts.len() % 3 != 0 {
                return Err(format!("parameter 'waypoints.points' must hold x y z triples (a multiple of 3 values, at least 3), got {}", pts.len()));
            }
            let v = num(s, "waypoints.speed")?;
            if v <= 0.0 {
                return Err(format!("parameter 'waypoints.speed' must be > 0, got {v}"));
            }
            let mut prev = start.translation.vector;
            let mut wps = Vec::with_capacity(pts.len() / 3);
            for (i, c) in pts.chunks(3).enumerate() {
                let p = Vector3::new(c[0], c[1], c[2]);
                let dist = (p - prev).norm();
                if dist < 1e-9 {
                    return Err(format!(
                        "parameter 'waypoints.points': waypoint {i} repeats the previous point"
                    ));
                }
                // quintic timing: peak speed 1.875 dist / T = speed
                wps.push((
                    Isometry3::from_parts(Translation3::from(p), start.rotation),
                    1.875 * dist / v,
                ));
                prev = p;
            }
            Ok(Box::new(
                WaypointPath::new(start, &wps).map_err(|r| e("waypoints", r))?,
            ))
        }
        "arc" => {
            // a rotating arc (issue 9): the object turns about a vertical axis with its path
            let t = RotatingArc::new(
                start,
                num(s, "arc.radius")?,
                num(s, "arc.angle")?,
                num(s, "arc.speed")?,
                num(s, "arc.accel")?,
                num(s, "arc.angular_speed")?,
                num(s, "arc.angular_accel")?,
            )
            .map_err(|r| e("arc", r))?;
            Ok(Box::new(t))
        }
        "hold" => {
            // the object at rest (issue 9: pushes on the held object)
            let t = Hold::new(start, num(s, "hold.duration")?).map_err(|r| e("hold", r))?;
            Ok(Box::new(t))
        }
        o => Err(format!(
            "parameter 'kind' must be figure_eight, line, waypoints, arc or hold, got '{o}'"
        )),
    }
}

fn check(v: &ParamView<'_>) -> Result<(), String> {
    Mode::parse(v.str("mode").unwrap_or(""))?;
    build_trajectory(v).map(|_| ())
}

/// Declares every parameter and the validator (the whole trajectory is built to check a change).
pub fn declare(b: NodeBuilder) -> NodeBuilder {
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
        Param::string("kind", "figure_eight")
            .read_only()
            .description("figure_eight | line | waypoints | arc | hold"),
    )
    .declare(
        Param::f64("figure_eight.diameter", 0.5)
            .range(1e-3, 100.0, 0.0)
            .read_only()
            .description("Circle diameter d [m]"),
    )
    .declare(
        Param::f64("figure_eight.period", 20.0)
            .range(1e-3, 1e5, 0.0)
            .read_only()
            .description("Period T of one circle [s]"),
    )
    .declare(
        Param::f64("figure_eight.ramp", 1.0)
            .range(0.0, 1e5, 0.0)
            .read_only()
            .description("Smooth start/stop ramp [s] (<= period)"),
    )
    .declare(
        Param::f64_array("line.direction", &[1.0, 0.0, 0.0])
            .read_only()
            .description("Direction of the line (world) [-]"),
    )
    .declare(
        Param::f64("line.length", 0.5)
            .range(0.0, 1e3, 0.0)
            .read_only()
            .description("Length [m]"),
    )
    .declare(
        Param::f64("line.speed", 0.05)
            .range(0.0, 10.0, 0.0)
            .read_only()
            .description("Cruise speed [m/s]"),
    )
    .declare(
        Param::f64("line.accel", 0.05)
            .range(0.0, 100.0, 0.0)
            .read_only()
            .description("Acceleration [m/s^2]"),
    )
    .declare(
        Param::f64_array("waypoints.points", &[0.5, 0.0, 0.0])
            .read_only()
            .description("Waypoints x y z ... flattened (world) [m]"),
    )
    .declare(
        Param::f64("waypoints.speed", 0.05)
            .range(0.0, 10.0, 0.0)
            .read_only()
            .description("Peak speed on each segment [m/s]"),
    )
    .declare(Param::f64("arc.radius", 1.0).range(0.0, 1e3, 0.0).read_only().description("Rotating arc: turning radius, centre to the left of the start (angle > 0) [m]; 0 turns in place"))
    .declare(Param::f64("arc.angle", std::f64::consts::FRAC_PI_2).range(-12.6, 12.6, 0.0).read_only().description("Rotating arc: turn angle about world z [rad] (> 0 counter-clockwise)"))
    .declare(Param::f64("arc.speed", 0.05).range(0.0, 10.0, 0.0).read_only().description("Rotating arc: speed bound of the object origin [m/s]"))
    .declare(Param::f64("arc.accel", 0.05).range(0.0, 100.0, 0.0).read_only().description("Rotating arc: acceleration bound of the object origin [m/s^2]"))
    .declare(Param::f64("arc.angular_speed", 0.05).range(0.0, 10.0, 0.0).read_only().description("Rotating arc: turn rate bound [rad/s]"))
    .declare(Param::f64("arc.angular_accel", 0.05).range(0.0, 100.0, 0.0).read_only().description("Rotating arc: turn acceleration bound [rad/s^2]"))
    .declare(Param::f64("hold.duration", 10.0).range(0.0, 1e5, 0.0).read_only().description("Hold: time at rest at the start pose [s]"))
    .declare(
        Param::f64_array("start.position", &[0.0, 0.0, 0.0])
            .read_only()
            .description("Object initial position (world) [m]"),
    )
    .declare(
        Param::f64("stop.linear_deceleration", coop_control::controlled_stop::DEFAULT_LINEAR_DECELERATION)
            .range(1e-3, 10.0, 0.0)
            .read_only()
            .description("Controlled stop (STOPPED/HOLDING): deceleration bound of the object origin along its path [m/s^2]"),
    )
    .declare(
        Param::f64("stop.angular_deceleration", coop_control::controlled_stop::DEFAULT_ANGULAR_DECELERATION)
            .range(1e-3, 20.0, 0.0)
            .read_only()
            .description("Controlled stop: deceleration bound of the object's rotation [rad/s^2]"),
    )
    .declare(
        Param::string_array("arms", &[])
            .read_only()
            .description("Arms that must be in the RUNNING team status (empty: no check)"),
    )
    .validator(check)
}

/// What the node publishes for a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Desired {
    pub pose: Isometry3<f64>,
    /// Body twist (object frame).
    pub twist: Vector6<f64>,
}

/// Start/hold logic, a pure function of the steps (tested without DDS).
pub struct Schedule {
    traj: Box<dyn Trajectory + Send>,
    start_pose: Isometry3<f64>,
    clock: StepClock,
    /// Start time t_s (ns) once RUNNING was seen.
    pub start_ns: Option<i64>,
    /// Deceleration bounds of a controlled stop: object origin (m/s^2), rotation (rad/s^2).
    stop_deceleration: (f64, f64),
    /// The controlled stop after a HOLDING/STOPPED status (after the start): its first step and its
    /// time scaling of the path.
    pub stopped_from: Option<(i64, ControlledStop)>,
}

impl Schedule {
    /// The schedule of `traj` on steps of `ts_ns` nanoseconds; a stop decelerates the object within
    /// `stop_deceleration` (m/s^2, rad/s^2; both > 0).
    pub fn new(
        traj: Box<dyn Trajectory + Send>,
        ts_ns: i64,
        stop_deceleration: (f64, f64),
    ) -> Self {
        let start_pose = traj.sample(0.0).pose;
        Schedule {
            traj,
            start_pose,
            clock: StepClock::from_nanos(ts_ns),
            start_ns: None,
            stop_deceleration,
            stopped_from: None,
        }
    }

    /// Path time of step k (s after t_s; None before the start).
    fn path_time(&self, k: i64) -> Option<f64> {
        let tk = k as i128 * self.clock.ts_ns() as i128;
        let ts = self.start_ns? as i128;
        (tk >= ts).then(|| (tk - ts) as f64 * 1e-9)
    }

    /// A controlled stop from step `from` on (after the start; a second stop keeps the first). The
    /// motion of step `from` is the path's; from there the object decelerates along its path to rest
    /// ([`ControlledStop`]). Err: the deceleration bounds are not > 0.
    pub fn stop_from(&mut self, from: i64) -> Result<(), coop_control::ControlError> {
        if self.stopped_from.is_some() {
            return Ok(());
        }
        let Some(tau0) = self.path_time(from) else {
            return Ok(());
        };
        let (lin, ang) = self.stop_deceleration;
        let stop = ControlledStop::new(self.traj.as_ref(), tau0, lin, ang)?;
        self.stopped_from = Some((from, stop));
        Ok(())
    }
    pub fn duration(&self) -> f64 {
        self.traj.duration()
    }
    /// Desired motion of step k.
    pub fn desired(&self, k: i64) -> Desired {
        if let Some((k0, stop)) = self.stopped_from {
            if k >= k0 {
                let t = (k - k0) as f64 * self.clock.ts_ns() as f64 * 1e-9;
                let s = stop.sample(self.traj.as_ref(), t);
                return Desired {
                    pose: s.pose,
                    twist: s.body_twist(),
                };
            }
        }
        match self.path_time(k) {
            Some(t) => {
                let s: TrajectorySample = self.traj.sample(t);
                let twist = if t >= self.traj.duration() {
                    Vector6::zeros()
                } else {
                    s.body_twist()
                };
                Desired {
                    pose: s.pose,
                    twist,
                }
            }
            None => Desired {
                pose: self.start_pose,
                twist: Vector6::zeros(),
            },
        }
    }
}

/// The trajectory component.
pub struct ObjectTrajectoryNode {
    node: NodeHandle,
    schedule: Schedule,
    arms: Vec<String>,
    clock: Subscription<Clock>,
    status: Subscription<TeamStatus>,
    pose_pub: Publisher<PoseStamped>,
    twist_pub: Publisher<TwistStamped>,
    last_sent: Option<i64>,
    /// Newest /clock step seen (a tick at or before it is a resend).
    last_clock: Option<i64>,
    finished_logged: bool,
}

impl Spin for ObjectTrajectoryNode {
    type Error = NodeError;

    /// Every queued team status, then one /clock tick, until both queues are empty (a status
    /// queued before a tick applies to it). No timer: it waits for messages only.
    fn spin_once(&mut self, _now: std::time::Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        loop {
            // every received message goes back to its topic's pool after its handler
            while let Some(s) = self.status.try_recv() {
                self.on_status(&s);
                self.status.recycle(s);
                busy = true;
            }
            match self.clock.try_recv() {
                Some(m) => {
                    let r = self.on_clock(&m);
                    self.clock.recycle(m);
                    r?;
                    busy = true;
                }
                None => break,
            }
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle { until: None }
        })
    }
}

impl ObjectTrajectoryNode {
    pub fn new(node: NodeHandle) -> Result<Self, NodeError> {
        let st = node.params().clone();
        let ts = st.get_f64("ts").unwrap_or(0.001);
        let traj = build_trajectory(&*st).map_err(|r| NodeError::Config {
            param: "(trajectory)".into(),
            reason: r,
        })?;
        let arms = match st.get("arms") {
            Some(ParamValue::StringArray(a)) => a,
            _ => vec![],
        };
        let rel = qos::reliable_state();
        let clock = node.subscription::<Clock>(topics::CLOCK, qos::clock())?;
        let status = node.subscription::<TeamStatus>(topics::TEAM_STATUS, qos::latched())?;
        let pose_pub = node.publisher::<PoseStamped>(topics::OBJECT_DESIRED_POSE, rel.clone())?;
        let twist_pub = node.publisher::<TwistStamped>(topics::OBJECT_DESIRED_TWIST, rel)?;
        let stop = (
            st.get_f64("stop.linear_deceleration").unwrap_or(0.0),
            st.get_f64("stop.angular_deceleration").unwrap_or(0.0),
        );
        let schedule = Schedule::new(traj, StepClock::from_secs(ts).ts_ns(), stop);
        log_info!(
            node.logger(),
            "{} up: kind {}, {:.3} s long, holding the start pose until {} is RUNNING",
            node.fully_qualified_name(),
            st.get_string("kind").unwrap_or_default(),
            schedule.duration(),
            topics::TEAM_STATUS
        );
        Ok(ObjectTrajectoryNode {
            node,
            schedule,
            arms,
            clock,
            status,
            pose_pub,
            twist_pub,
            last_sent: None,
            last_clock: None,
            finished_logged: false,
        })
    }

    /// Loops until shutdown ([`coop_runtime::spin_alone`] over [`Spin::spin_once`]).
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        coop_runtime::spin_alone(&mut self, &node)
    }

    fn on_status(&mut self, m: &TeamStatus) {
        let k = self.schedule.clock.step_of_time(&m.header.stamp);
        if m.state == TeamStatus::RUNNING && self.schedule.start_ns.is_none() {
            if let Some(a) = self.arms.iter().find(|a| !m.arm_names.contains(a)) {
                log_warn!(
                    self.node.logger(),
                    "RUNNING status without arm '{a}' (team {:?}): not starting",
                    m.arm_names
                );
                return;
            }
            let ts = m.header.stamp.to_nanos();
            if let Some(l) = self.last_sent {
                if k <= l {
                    log_warn!(self.node.logger(), "start time t_s = {:.3} s (step {k}) arrived after step {l} was already sent as a hold", ts as f64 * 1e-9);
                }
            }
            self.schedule.start_ns = Some(ts);
            log_info!(
                self.node.logger(),
                "RUNNING: trajectory starts at t_s = {:.3} s (step {k})",
                ts as f64 * 1e-9
            );
        } else if (m.state == TeamStatus::HOLDING || m.state == TeamStatus::STOPPED)
            && self.schedule.start_ns.is_some()
            && self.schedule.stopped_from.is_none()
        {
            let from = self.last_sent.map_or(k, |l| l + 1).max(k);
            match self.schedule.stop_from(from) {
                Ok(()) => log_info!(
                    self.node.logger(),
                    "team status {} ({}): controlled stop from step {from}, at rest {:.3} s later",
                    m.state,
                    m.reason,
                    self.schedule.stopped_from.map_or(0.0, |(_, s)| s.duration)
                ),
                // the bounds are checked at start-up: this cannot happen
                Err(e) => log_warn!(self.node.logger(), "controlled stop: {e}"),
            }
        }
    }

    fn on_clock(&mut self, m: &Clock) -> Result<(), NodeError> {
        let k = self.schedule.clock.step_of_time(&m.clock);
        // A clock tick seen before is the sim bridge resending a step whose inputs did not all
        // arrive (e.g. sent before discovery completed): republish that step's samples, so that
        // an arm that missed them is not left waiting forever (idempotent, protocol rule).
        let resend = StepClass::of(k, self.last_clock).is_old();
        self.last_clock = Some(self.last_clock.map_or(k, |c| c.max(k)));
        for j in [k, k + 1] {
            if !resend && self.last_sent.is_some_and(|l| j <= l) {
                continue;
            }
            self.publish_step(j)?;
        }
        Ok(())
    }

    fn publish_step(&mut self, j: i64) -> Result<(), NodeError> {
        {
            let d = self.schedule.desired(j);
            let stamp = self.schedule.clock.stamp_of(j);
            let p = &d.pose.translation.vector;
            let q = d.pose.rotation.quaternion();
            // loaned messages (an earlier message's contents: every field is set, the frame
            // ids' capacity is reused)
            let mut pose = self.pose_pub.loan();
            pose.header.stamp = stamp.clone();
            pose.header.frame_id.clear();
            pose.header.frame_id.push_str(frames::WORLD);
            pose.pose = Pose {
                position: Point {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                },
                orientation: QuatMsg {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
            };
            self.pose_pub.publish(pose)?;
            let t = &d.twist;
            let mut twist = self.twist_pub.loan();
            twist.header.stamp = stamp;
            twist.header.frame_id.clear();
            twist.header.frame_id.push_str(frames::OBJECT);
            twist.twist = Twist {
                linear: V3 {
                    x: t[0],
                    y: t[1],
                    z: t[2],
                },
                angular: V3 {
                    x: t[3],
                    y: t[4],
                    z: t[5],
                },
            };
            self.twist_pub.publish(twist)?;
            self.last_sent = Some(self.last_sent.map_or(j, |l| l.max(j)));
            if let Some(ts) = self.schedule.start_ns {
                let t = (j as f64 * self.schedule.clock.ts_ns() as f64 - ts as f64) * 1e-9;
                if !self.finished_logged && t >= self.schedule.duration() {
                    self.finished_logged = true;
                    log_info!(
                        self.node.logger(),
                        "trajectory finished at step {j}: holding the final pose"
                    );
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_holds_then_follows_then_holds() {
        let f = FigureEight::new(Isometry3::translation(1.0, 2.0, 0.5), 0.5, 20.0, 1.0).unwrap();
        let mut s = Schedule::new(Box::new(f), 1_000_000, (0.2, 0.4));
        let d = s.desired(100);
        assert_eq!(d.twist, Vector6::zeros());
        assert!((d.pose.translation.vector - Vector3::new(1.0, 2.0, 0.5)).norm() < 1e-12);
        s.start_ns = Some(50_000_000); // t_s = 0.05 s = step 50
        assert_eq!(s.desired(49).twist, Vector6::zeros());
        // 10 s after the start: mid-loop, speed v_max
        let d = s.desired(50 + 10_000);
        assert!(
            (d.twist.fixed_rows::<3>(0).norm() - f.v_max()).abs() < 1e-9,
            "{}",
            d.twist
        );
        assert!(
            (d.pose.translation.vector - f.sample(10.0).pose.translation.vector).norm() < 1e-12
        );
        // after 41 s: the final pose (the start point), zero twist
        let d = s.desired(50 + 45_000);
        assert_eq!(d.twist, Vector6::zeros());
        assert!((d.pose.translation.vector - Vector3::new(1.0, 2.0, 0.5)).norm() < 1e-9);
        // a controlled stop from step 3000 (t = 2.95 s): the motion of step 3000 is the path's, then
        // it decelerates at 0.2 m/s^2 along the path and rests on it
        let path = s.desired(3000);
        s.stop_from(3000).unwrap();
        assert!((s.desired(3000).twist - path.twist).norm() < 1e-12);
        let (_, stop) = s.stopped_from.unwrap();
        let v0 = path.twist.fixed_rows::<3>(0).norm();
        assert!((stop.duration - v0 / 0.2).abs() < 1e-9, "{stop:?}");
        let rest = s.desired(5000);
        assert_eq!(rest.twist, Vector6::zeros());
        let on_path = f.sample(2.95 + 0.5 * stop.duration).pose.translation.vector;
        assert!((rest.pose.translation.vector - on_path).norm() < 1e-9);
        assert!(s.desired(3100).twist.norm() < path.twist.norm());
    }
}

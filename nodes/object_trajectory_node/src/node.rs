//! The trajectory component: `/clock` and `/team/status` in, the desired pose and twist of steps k and
//! k+1 out ([`crate::schedule::Schedule`]).

use coop_graph::{frames, topics};
use coop_lockstep::liveness::{silence_timeout, Liveness};
use coop_lockstep::{Mode, StepClass, StepClock};
use coop_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion as QuatMsg, Twist, TwistStamped, Vector3 as V3,
};
use coop_msgs::msg::TeamStatus;
use coop_msgs::rosgraph_msgs::Clock;
use coop_runtime::{log_info, log_warn, qos, NodeHandle, Publisher, Spin, Subscription, Turn};

use crate::parameters::Params;
use crate::schedule::Schedule;
use crate::trajectory_params::build_trajectory;
use crate::NodeError;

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
    /// When the team status was last heard (fail safe: a silent supervisor starts the controlled stop).
    status_live: Liveness,
}

impl Spin for ObjectTrajectoryNode {
    type Error = NodeError;

    /// Every queued team status, then one /clock tick, until both queues are empty (a status
    /// queued before a tick applies to it); then the fail safe: a team status silent for
    /// `silence_timeout` while the trajectory runs starts the controlled stop.
    fn spin_once(&mut self, now: std::time::Instant) -> Result<Turn, NodeError> {
        let mut busy = false;
        loop {
            // every received message goes back to its topic's pool after its handler
            while let Some(s) = self.status.try_recv() {
                self.status_live.heard(now);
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
        let moving = self.schedule.start_ns.is_some() && self.schedule.stopped_from.is_none();
        if moving {
            if let Some(d) = self.status_live.silent_for(now) {
                let from = self.last_sent.map_or(0, |l| l + 1);
                match self.schedule.stop_from(from) {
                    Ok(()) => log_warn!(
                        self.node.logger(),
                        "fail-safe: no team status for {:.3} s (the supervisor is silent): controlled stop from step {from}",
                        d.as_secs_f64()
                    ),
                    Err(e) => log_warn!(self.node.logger(), "controlled stop: {e}"),
                }
            }
        }
        Ok(if busy {
            Turn::Busy
        } else {
            Turn::Idle {
                until: self
                    .status_live
                    .deadline()
                    .filter(|_| moving)
                    .map(|d| d + std::time::Duration::from_millis(1)),
            }
        })
    }
}

impl ObjectTrajectoryNode {
    pub fn new(node: NodeHandle) -> Result<Self, NodeError> {
        let st = Params::from_store(node.params())?;
        let ts = st.ts;
        let traj = build_trajectory(&st).map_err(|r| NodeError::Config {
            param: "(trajectory)".into(),
            reason: r,
        })?;
        let arms = st.arms.clone();
        let rel = qos::reliable_state();
        let clock = node.subscription::<Clock>(topics::CLOCK, qos::clock())?;
        let status = node.subscription::<TeamStatus>(topics::TEAM_STATUS, qos::latched())?;
        let pose_pub = node.publisher::<PoseStamped>(topics::OBJECT_DESIRED_POSE, rel.clone())?;
        let twist_pub = node.publisher::<TwistStamped>(topics::OBJECT_DESIRED_TWIST, rel)?;
        let stop = (st.stop.linear_deceleration, st.stop.angular_deceleration);
        let schedule = Schedule::new(traj, StepClock::from_secs(ts).ts_ns(), stop);
        let mode = Mode::parse(&st.mode).map_err(|reason| NodeError::Config {
            param: "mode".into(),
            reason,
        })?;
        let bound = silence_timeout(mode, st.silence_timeout);
        log_info!(
            node.logger(),
            "{} up: kind {}, {:.3} s long, holding the start pose until {} is RUNNING",
            node.fully_qualified_name(),
            st.kind,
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
            status_live: Liveness::new(bound),
        })
    }

    /// Loops until shutdown ([`coop_runtime::spin_alone`] over [`Spin::spin_once`]).
    pub fn run(mut self) -> Result<(), NodeError> {
        let node = self.node.clone();
        coop_runtime::spin_alone(&mut self, &node)
    }

    fn on_status(&mut self, m: &TeamStatus) {
        let k = self.schedule.clock().step_of_time(&m.header.stamp);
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
        let k = self.schedule.clock().step_of_time(&m.clock);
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
            let stamp = self.schedule.clock().stamp_of(j);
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
                let t = (j as f64 * self.schedule.clock().ts_ns() as f64 - ts as f64) * 1e-9;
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

//! The arm node's outputs: `joint_reference` (q_r, qdot_r, qddot_r) of each computed step and `ee_pose`
//! (x_i, platform frame), both rebuilt in place in a cache that answers a resend of the computed step
//! ([`Outputs::republish`]), `sensor_offset` (the sensor tare's offset, on every change) and the 1 Hz
//! `/diagnostics`. Every message is built in a kept or loaned message: no allocation per step after the
//! first.

use std::time::Instant;

use coop_control::grasp_estimation::EstimatorPhase;
use coop_graph::topics;
use coop_lockstep::{diagnostics, DropTable, StepClock};
use coop_msgs::builtin_interfaces::Duration as RosDuration;
use coop_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus};
use coop_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, Quaternion as QuatMsg, Vector3 as Vec3Msg, WrenchStamped,
};
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_runtime::{qos, NodeHandle, Publisher};
use nalgebra::{Isometry3, SVector, Vector6};

use crate::kinematics::ARM_DOF;
use crate::topics::{own_topic, DIAGNOSTICS};
use crate::NodeError;

/// A pose as a `geometry_msgs/Pose`.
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

/// The outputs of the last computed step, republished on a resend.
struct Cached {
    reference: JointTrajectory,
    ee_pose: PoseStamped,
}

/// The arm's publishers and the cache of the last computed step's outputs.
pub struct Outputs {
    clock: StepClock,
    /// The frame of `ee_pose` (the platform's namespace).
    platform: String,
    /// The model's joint names, in the reference's order.
    joint_names: Vec<String>,
    ref_pub: Publisher<JointTrajectory>,
    pose_pub: Publisher<PoseStamped>,
    diag_pub: Publisher<DiagnosticArray>,
    offset_pub: Publisher<WrenchStamped>,
    /// The last published sensor offset (none yet: the first step publishes it) and its message.
    offset_sent: Option<Vector6<f64>>,
    offset_msg: WrenchStamped,
    last: Option<Cached>,
    /// Wall time of the last diagnostics.
    pub last_diag: Instant,
}

impl Outputs {
    /// Creates the publishers of `joint_reference`, `ee_pose` and `/diagnostics`.
    pub fn new(
        node: &NodeHandle,
        clock: StepClock,
        platform: &str,
        joint_names: Vec<String>,
        sensor_frame: &str,
    ) -> Result<Outputs, NodeError> {
        let rel = qos::reliable_state();
        let ref_pub =
            node.publisher::<JointTrajectory>(&own_topic(topics::joint_reference), rel.clone())?;
        let pose_pub = node.publisher::<PoseStamped>(&own_topic(topics::ee_pose), rel.clone())?;
        let diag_pub = node.publisher::<DiagnosticArray>(DIAGNOSTICS, rel)?;
        let offset_pub =
            node.publisher::<WrenchStamped>(&own_topic(topics::sensor_offset), qos::latched())?;
        let mut offset_msg = WrenchStamped::default();
        offset_msg.header.frame_id = sensor_frame.to_string();
        Ok(Outputs {
            offset_pub,
            offset_sent: None,
            offset_msg,
            clock,
            platform: platform.to_string(),
            joint_names,
            ref_pub,
            pose_pub,
            diag_pub,
            last: None,
            last_diag: Instant::now(),
        })
    }

    /// Fills `msg` (a loaned or cached message: every field is set, the frame id's capacity is
    /// reused) with the end-effector pose `x` (platform frame) of step `k`.
    fn fill_ee_pose(&self, msg: &mut PoseStamped, k: i64, x: &Isometry3<f64>) {
        msg.header.stamp = self.clock.stamp_of(k);
        msg.header.frame_id.clone_from(&self.platform);
        msg.pose = pose_msg(x);
    }

    /// Publishes `ee_pose(k)` (a loaned message): `x` is FK of the measured `q(k)`.
    pub fn publish_ee_pose(&self, k: i64, x: &Isometry3<f64>) -> Result<(), NodeError> {
        let mut pose = self.pose_pub.loan();
        self.fill_ee_pose(&mut pose, k, x);
        self.pose_pub.publish(pose)?;
        Ok(())
    }

    /// Publishes the joint reference of the computed step `k` and caches it with `ee_pose(k)` (`x`) for
    /// resends. The cached messages are rebuilt in place (capacities kept: no allocation after the first
    /// step) and published as loaned copies.
    pub fn publish_reference(
        &mut self,
        k: i64,
        pos: &SVector<f64, ARM_DOF>,
        vel: &SVector<f64, ARM_DOF>,
        acc: &SVector<f64, ARM_DOF>,
        x: &Isometry3<f64>,
    ) -> Result<(), NodeError> {
        let mut cached = self.last.take().unwrap_or_else(|| Cached {
            reference: JointTrajectory::default(),
            ee_pose: PoseStamped::default(),
        });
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
        self.fill_ee_pose(&mut cached.ee_pose, k, x);
        let published = self.ref_pub.publish_from(&cached.reference);
        self.last = Some(cached);
        published?;
        Ok(())
    }

    /// Publishes the sensor offset subtracted from step `k` on when it differs from the last one published
    /// (and at the first step): latched, so a late subscriber gets the one in force.
    pub fn publish_sensor_offset(
        &mut self,
        k: i64,
        offset: &Vector6<f64>,
    ) -> Result<(), NodeError> {
        if self.offset_sent.as_ref() == Some(offset) {
            return Ok(());
        }
        self.offset_sent = Some(*offset);
        let m = &mut self.offset_msg;
        m.header.stamp = self.clock.stamp_of(k);
        m.wrench.force = Vec3Msg {
            x: offset[0],
            y: offset[1],
            z: offset[2],
        };
        m.wrench.torque = Vec3Msg {
            x: offset[3],
            y: offset[4],
            z: offset[5],
        };
        self.offset_pub.publish_from(&self.offset_msg)?;
        Ok(())
    }

    /// A resend of the computed step: its cached reference and ee_pose again.
    pub fn republish(&self) -> Result<(), NodeError> {
        if let Some(c) = &self.last {
            self.ref_pub.publish_from(&c.reference)?;
            self.pose_pub.publish_from(&c.ee_pose)?;
        }
        Ok(())
    }

    /// The 1 Hz DiagnosticArray: counters per topic and reason, the last computed step, holding or not,
    /// and the grasp estimator's state (`crate::options_runtime`) when it estimates: what the converged
    /// flag of /{arm}/grasp_estimate means.
    pub fn publish_diagnostics(
        &mut self,
        node: &NodeHandle,
        last: Option<i64>,
        holding: Option<&str>,
        drops: &DropTable,
        estimator: Option<(EstimatorPhase, f64, f64)>,
    ) {
        self.last_diag = Instant::now();
        let mut extra = vec![("last step".to_string(), last.unwrap_or(-1).to_string())];
        if let Some((phase, res_deg, res_m)) = estimator {
            extra.push(("grasp_estimation phase".into(), phase.name().into()));
            extra.push((
                "grasp_estimation resolution".into(),
                format!("{res_deg:.3} deg, {:.2} cm", res_m * 100.0),
            ));
        }
        let (level, message) = match holding {
            Some(why) => (DiagnosticStatus::WARN, format!("HOLDING: {why}")),
            None => diagnostics::running(drops),
        };
        let msg = diagnostics::diagnostic_array(
            node.fully_qualified_name(),
            self.clock.stamp_of(last.unwrap_or(0)),
            level,
            message,
            drops,
            extra,
        );
        if let Err(e) = self.diag_pub.publish(msg) {
            coop_runtime::log_error!(node.logger(), "diagnostics: {e}");
        }
    }
}

//! The messages of one step, built once (names, frame ids, vector lengths) and refilled in place every
//! step, so a step only writes numbers. The runtime's `publish` takes a message by value, so sending still
//! clones each message (that is the only per-step allocation of the bridge).

use coop_graph::frames;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Pose, PoseStamped, Transform, TransformStamped, WrenchStamped};
use coop_msgs::msg::TeamStatus;
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::std_msgs::Header;
use coop_msgs::tf2_msgs::TFMessage;
use coop_world::World;
use nalgebra::Isometry3;

use crate::summary::Summary;
use coop_lockstep::StepClock;

/// Where one /tf transform comes from.
#[derive(Debug, Clone, Copy)]
enum TfSource {
    /// world -> platformK.
    Platform(usize),
    /// platformK -> a frame of arm i's chain (index into `World::arm_link_poses`).
    ArmFrame { arm: usize, frame: usize },
    /// world -> object.
    Object,
    /// object -> graspI (the TRUE grasp frame).
    Grasp(usize),
}

/// Every message the bridge publishes per step, plus the run summary.
pub struct Outputs {
    /// A test's force spike on one arm's measured wrench ([`crate::spike`]), added in [`Outputs::fill`].
    pub spike: Option<crate::spike::WrenchSpike>,
    pub clock: Clock,
    pub joint_states: Vec<JointState>,
    pub wrenches: Vec<WrenchStamped>,
    /// Per platform: its odometry (`odom`) and the true pose (`ground_truth`).
    pub odoms: Vec<Odometry>,
    pub ground_truths: Vec<Odometry>,
    pub object_pose: PoseStamped,
    pub tf: TFMessage,
    tf_sources: Vec<TfSource>,
    frame_buf: Vec<Isometry3<f64>>,
    base_inv: Isometry3<f64>,
    pub summary: Summary,
}

fn set_pose(p: &mut Pose, iso: &Isometry3<f64>) {
    let t = iso.translation.vector;
    let q = iso.rotation;
    p.position.x = t.x;
    p.position.y = t.y;
    p.position.z = t.z;
    p.orientation.x = q.i;
    p.orientation.y = q.j;
    p.orientation.z = q.k;
    p.orientation.w = q.w;
}

fn set_transform(tr: &mut Transform, iso: &Isometry3<f64>) {
    let t = iso.translation.vector;
    let q = iso.rotation;
    tr.translation.x = t.x;
    tr.translation.y = t.y;
    tr.translation.z = t.z;
    tr.rotation.x = q.i;
    tr.rotation.y = q.j;
    tr.rotation.z = q.k;
    tr.rotation.w = q.w;
}

fn header(frame_id: &str) -> Header {
    Header {
        stamp: Time::default(),
        frame_id: frame_id.to_string(),
    }
}

fn tf_entry(parent: &str, child: &str) -> TransformStamped {
    TransformStamped {
        header: header(parent),
        child_frame_id: child.to_string(),
        transform: Transform::default(),
    }
}

impl Outputs {
    /// Builds the message templates for the world's team.
    pub fn new(
        world: &mut World,
        arms: &[String],
        platforms: &[String],
        robots: &[String],
    ) -> Outputs {
        let joint_states = (0..world.num_arms())
            .map(|i| {
                let n = world.joint_names(i).len();
                JointState {
                    header: header(""),
                    name: world.joint_names(i).to_vec(),
                    position: vec![0.0; n],
                    velocity: vec![0.0; n],
                    effort: vec![0.0; n],
                }
            })
            .collect();
        let wrenches = arms
            .iter()
            .map(|a| WrenchStamped {
                header: header(&frames::arm_ft_sensor(a)),
                ..Default::default()
            })
            .collect();
        let odoms: Vec<Odometry> = platforms
            .iter()
            .map(|p| Odometry {
                header: header(frames::WORLD),
                child_frame_id: frames::platform(p),
                ..Default::default()
            })
            .collect();
        let ground_truths = odoms.clone();
        let mut tf = TFMessage::default();
        let mut src = vec![];
        for (k, p) in platforms.iter().enumerate() {
            tf.transforms
                .push(tf_entry(frames::WORLD, &frames::platform(p)));
            src.push(TfSource::Platform(k));
        }
        let mut seen: Vec<String> = vec![];
        for (i, a) in arms.iter().enumerate() {
            let k = world.arm_platform(i);
            let parent = frames::platform(&platforms[k]);
            let cfg = world.config().arms[i].clone();
            let model = world.arm_model(i);
            let names: Vec<(String, Option<usize>)> = model
                .frames()
                .iter()
                .map(|f| (f.name.clone(), f.parent))
                .collect();
            // URDF links as `{robot}/{link}` (RViz RobotModel with TF prefix = robot name).
            for (f, (name, _)) in names.iter().enumerate() {
                let child = format!("{}/{}", robots[k], name);
                if !seen.contains(&child) {
                    tf.transforms.push(tf_entry(&parent, &child));
                    src.push(TfSource::ArmFrame { arm: i, frame: f });
                    seen.push(child);
                }
            }
            // The suite's frame names.
            // the arm's base: the link its first joint is mounted on (not the last fixed link of the
            // model: a left arm's chain also carries the right arm's base link as a fixed frame)
            let base = (model.nq() > 0).then(|| model.joint_parent_frame(0));
            let flange = names.iter().position(|(n, _)| n.contains("flange"));
            let sensor = names.iter().position(|(n, _)| *n == cfg.sensor_link);
            let ee = names.iter().position(|(n, _)| *n == cfg.tip_link);
            for (idx, child) in [
                (base, frames::arm_base(a)),
                (flange, frames::arm_flange(a)),
                (sensor, frames::arm_ft_sensor(a)),
                (ee, frames::arm_ee(a)),
            ] {
                if let Some(f) = idx {
                    tf.transforms.push(tf_entry(&parent, &child));
                    src.push(TfSource::ArmFrame { arm: i, frame: f });
                }
            }
        }
        tf.transforms.push(tf_entry(frames::WORLD, frames::OBJECT));
        src.push(TfSource::Object);
        for i in 0..arms.len() {
            tf.transforms
                .push(tf_entry(frames::OBJECT, &frames::grasp(i + 1)));
            src.push(TfSource::Grasp(i));
        }
        Outputs {
            spike: None,
            clock: Clock::default(),
            joint_states,
            wrenches,
            odoms,
            ground_truths,
            object_pose: PoseStamped {
                header: header(frames::WORLD),
                pose: Pose::default(),
            },
            tf,
            tf_sources: src,
            frame_buf: Vec::with_capacity(64),
            base_inv: Isometry3::identity(),
            summary: Summary::new(arms),
        }
    }

    /// Number of transforms in each /tf message.
    pub fn tf_len(&self) -> usize {
        self.tf.transforms.len()
    }

    /// Refills every message with the world's state of step `k`.
    pub fn fill(&mut self, world: &mut World, k: u64, clock: StepClock, with_tf: bool) {
        let stamp = clock.stamp_of(k as i64);
        self.clock.clock = stamp.clone();
        for (i, js) in self.joint_states.iter_mut().enumerate() {
            js.header.stamp = stamp.clone();
            world.measured_positions(i, &mut js.position);
            js.velocity.copy_from_slice(world.joint_velocities(i));
            js.effort.copy_from_slice(world.joint_torques(i));
        }
        for (i, w) in self.wrenches.iter_mut().enumerate() {
            let h = world.sensor_wrench(i);
            w.header.stamp = stamp.clone();
            w.wrench.force.x = h[0];
            w.wrench.force.y = h[1];
            w.wrench.force.z = h[2];
            w.wrench.torque.x = h[3];
            w.wrench.torque.y = h[4];
            w.wrench.torque.z = h[5];
            if let Some(f) = self.spike.as_ref().and_then(|s| s.force_at(i, k)) {
                w.wrench.force.x += f[0];
                w.wrench.force.y += f[1];
                w.wrench.force.z += f[2];
            }
        }
        for (kk, (o, g)) in self
            .odoms
            .iter_mut()
            .zip(self.ground_truths.iter_mut())
            .enumerate()
        {
            let p = world.platform(kk);
            for (m, iso, v) in [
                (o, p.odometry_isometry(), p.odometry_velocity()),
                (g, p.isometry(), p.velocity()),
            ] {
                m.header.stamp = stamp.clone();
                set_pose(&mut m.pose.pose, &iso);
                m.twist.twist.linear.x = v.x;
                m.twist.twist.linear.y = v.y;
                m.twist.twist.linear.z = 0.0;
                m.twist.twist.angular.z = v.z;
            }
        }
        self.object_pose.header.stamp = stamp.clone();
        set_pose(&mut self.object_pose.pose, &world.object_pose());
        if with_tf {
            let mut last_arm = usize::MAX;
            for (tr, s) in self.tf.transforms.iter_mut().zip(&self.tf_sources) {
                tr.header.stamp = stamp.clone();
                let iso = match *s {
                    TfSource::Platform(p) => world.platform(p).isometry(),
                    TfSource::Object => world.object_pose(),
                    TfSource::Grasp(i) => world.true_grasp(i).grasp_frame(&Isometry3::identity()),
                    TfSource::ArmFrame { arm, frame } => {
                        if arm != last_arm {
                            last_arm = arm;
                            self.frame_buf.clear();
                            self.frame_buf.extend_from_slice(world.arm_link_poses(arm));
                            self.base_inv =
                                world.platform(world.arm_platform(arm)).isometry().inverse();
                        }
                        self.base_inv * self.frame_buf[frame]
                    }
                };
                set_transform(&mut tr.transform, &iso);
            }
        }
    }

    /// A team status message (header.stamp = step `stamp_step`).
    pub fn status(
        &self,
        state: u8,
        reason: &str,
        stamp_step: u64,
        clock: StepClock,
        arms: &[String],
    ) -> TeamStatus {
        TeamStatus {
            header: Header {
                stamp: clock.stamp_of(stamp_step as i64),
                frame_id: String::new(),
            },
            state,
            reason: reason.to_string(),
            arm_names: arms.to_vec(),
            arm_ready: vec![state == TeamStatus::RUNNING; arms.len()],
            arm_fault: vec![false; arms.len()],
        }
    }
}

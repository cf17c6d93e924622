//! Reading a recorded run: a rosbag2 bag folder (`metadata.yaml` + MCAP files) or a bare `.mcap`,
//! written by our recorder (`coop_msgs::bag`), `ros2 bag record -s mcap`, `rosbags` or any MCAP
//! writer with the `ros2` profile and CDR messages. The topics of the protocol are decoded into
//! time series keyed by the header stamp (the simulation step's time); other topics are counted
//! and listed only.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use coop_graph::topics;
use coop_msgs::geometry_msgs::{Pose, PoseStamped, TwistStamped, WrenchStamped};
use coop_msgs::msg::{InternalWrenchArray, TeamStatus};
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::tf2_msgs::TFMessage;
use coop_msgs::trajectory_msgs::JointTrajectory;
use coop_msgs::RosMessage;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector6};
use serde::Serialize;

use crate::errors::AnalysisError;

/// Time in nanoseconds (header stamp, simulated time).
pub type Nanos = i64;

/// One arm's recorded topics (`/armI/...`).
#[derive(Debug, Clone, Default)]
pub struct ArmRecording {
    /// Namespace, e.g. `arm1`.
    pub name: String,
    /// `/armI/wrench`: wrench on the end effector by the object, sensor frame, (force; torque).
    pub wrench: Vec<(Nanos, Vector6<f64>)>,
    /// `header.frame_id` of the wrench messages.
    pub wrench_frame: String,
    /// `/armI/joint_states` positions.
    pub joint_states: Vec<(Nanos, Vec<f64>)>,
    /// `/armI/ee_pose`: end-effector pose in the platform frame.
    pub ee_pose: Vec<(Nanos, Isometry3<f64>)>,
    /// `header.frame_id` of the ee_pose messages (the platform).
    pub ee_frame: String,
    /// `/armI/joint_reference`: first point's positions.
    pub joint_reference: Vec<(Nanos, Vec<f64>)>,
    /// `/armI/sensor_offset`: the offset the arm subtracts from its wrench from each stamp on (its tare;
    /// empty: none, i.e. zero).
    pub sensor_offset: Vec<(Nanos, Vector6<f64>)>,
}

/// A transform of `/tf` (parent -> child) over time.
#[derive(Debug, Clone, Default)]
pub struct TfSeries {
    pub parent: String,
    pub samples: Vec<(Nanos, Isometry3<f64>)>,
}

/// Topic summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TopicSummary {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub count: u64,
}

/// `/platformK/odom` samples: time, pose in the world, twist (linear; angular) in the platform frame.
pub type OdomSeries = Vec<(Nanos, Isometry3<f64>, Vector6<f64>)>;

/// Everything decoded from a bag.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// The path given (folder or file).
    pub source: PathBuf,
    /// MCAP files read.
    pub files: Vec<PathBuf>,
    pub arms: BTreeMap<String, ArmRecording>,
    /// Each platform's true pose in the world and twist (linear; angular) in the platform frame:
    /// `/platformK/ground_truth` where it was recorded, else `/platformK/odom`.
    pub platforms: BTreeMap<String, OdomSeries>,
    /// `/platformK/odom` of the platforms whose ground truth was recorded too: what the robot's own
    /// odometry said (the wheel encoders' dead reckoning), beside the truth in `platforms`.
    pub odometry: BTreeMap<String, OdomSeries>,
    pub object_pose: Vec<(Nanos, Isometry3<f64>)>,
    pub object_desired_pose: Vec<(Nanos, Isometry3<f64>)>,
    /// Desired object body twist (object frame).
    pub object_desired_twist: Vec<(Nanos, Vector6<f64>)>,
    pub internal_wrench: Vec<(Nanos, InternalWrenchArray)>,
    pub team_status: Vec<(Nanos, TeamStatus)>,
    /// `/tf` and `/tf_static` by child frame.
    pub tf: BTreeMap<String, TfSeries>,
    pub topics: Vec<TopicSummary>,
    pub warnings: Vec<String>,
}

/// Which decoder a topic goes to.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Wrench(String),
    JointStates(String),
    EePose(String),
    JointReference(String),
    SensorOffset(String),
    Odom(String),
    GroundTruth(String),
    ObjectPose,
    ObjectDesiredPose,
    ObjectDesiredTwist,
    InternalWrench,
    TeamStatus,
    Tf,
    Other,
}

/// `(force; torque)` of a wrench message.
fn wrench6(m: &WrenchStamped) -> Vector6<f64> {
    let w = &m.wrench;
    Vector6::new(
        w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z,
    )
}

/// The value of a piecewise-constant `series` (stamps ascending) in force at `t`: the last with a stamp at
/// or before `t`.
pub fn in_force_at<T>(series: &[(Nanos, T)], t: Nanos) -> Option<&T> {
    let i = series.partition_point(|x| x.0 <= t);
    i.checked_sub(1).map(|j| &series[j].1)
}

/// Normalises `pkg/Type` and `pkg/msg/Type` to `pkg/msg/Type`.
fn canonical_type(t: &str) -> String {
    let parts: Vec<&str> = t.split('/').collect();
    match parts.as_slice() {
        [p, n] => format!("{p}/msg/{n}"),
        _ => t.to_string(),
    }
}

fn classify(topic: &str) -> (Kind, Option<&'static str>) {
    match topic {
        topics::OBJECT_POSE => return (Kind::ObjectPose, Some(PoseStamped::TYPE_NAME)),
        topics::OBJECT_DESIRED_POSE => {
            return (Kind::ObjectDesiredPose, Some(PoseStamped::TYPE_NAME))
        }
        topics::OBJECT_DESIRED_TWIST => {
            return (Kind::ObjectDesiredTwist, Some(TwistStamped::TYPE_NAME))
        }
        topics::OBJECT_INTERNAL_WRENCH => {
            return (Kind::InternalWrench, Some(InternalWrenchArray::TYPE_NAME))
        }
        topics::TEAM_STATUS => return (Kind::TeamStatus, Some(TeamStatus::TYPE_NAME)),
        topics::TF | "/tf_static" => return (Kind::Tf, Some(TFMessage::TYPE_NAME)),
        _ => {}
    }
    let parts: Vec<&str> = topic.trim_start_matches('/').split('/').collect();
    if let [ns, leaf] = parts.as_slice() {
        let ns = ns.to_string();
        return match *leaf {
            "wrench" => (Kind::Wrench(ns), Some(WrenchStamped::TYPE_NAME)),
            "joint_states" => (Kind::JointStates(ns), Some(JointState::TYPE_NAME)),
            "ee_pose" => (Kind::EePose(ns), Some(PoseStamped::TYPE_NAME)),
            "joint_reference" => (Kind::JointReference(ns), Some(JointTrajectory::TYPE_NAME)),
            "sensor_offset" => (Kind::SensorOffset(ns), Some(WrenchStamped::TYPE_NAME)),
            "odom" => (Kind::Odom(ns), Some(Odometry::TYPE_NAME)),
            "ground_truth" => (Kind::GroundTruth(ns), Some(Odometry::TYPE_NAME)),
            _ => (Kind::Other, None),
        };
    }
    (Kind::Other, None)
}

/// Pose message to isometry (quaternion normalised; a zero quaternion is the identity).
pub fn pose_to_iso(p: &Pose) -> Isometry3<f64> {
    let q = Quaternion::new(
        p.orientation.w,
        p.orientation.x,
        p.orientation.y,
        p.orientation.z,
    );
    let rot = if q.norm() > 1e-12 {
        UnitQuaternion::from_quaternion(q)
    } else {
        UnitQuaternion::identity()
    };
    Isometry3::from_parts(
        Translation3::new(p.position.x, p.position.y, p.position.z),
        rot,
    )
}

fn mcap_files(path: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    if !path.is_dir() {
        return Err(AnalysisError::NotABag {
            path: path.into(),
            reason: "no such file or folder".into(),
        });
    }
    let meta = path.join("metadata.yaml");
    let mut files = Vec::new();
    if meta.is_file() {
        let text =
            std::fs::read_to_string(&meta).map_err(|e| AnalysisError::io(&meta, "read", e))?;
        let v: serde_yaml::Value =
            serde_yaml::from_str(&text).map_err(|e| AnalysisError::NotABag {
                path: meta.clone(),
                reason: format!("metadata.yaml is not YAML: {e}"),
            })?;
        let info = &v["rosbag2_bagfile_information"];
        if info.is_null() {
            return Err(AnalysisError::NotABag {
                path: meta,
                reason: "no rosbag2_bagfile_information".into(),
            });
        }
        let storage = info["storage_identifier"].as_str().unwrap_or("");
        if !storage.is_empty() && storage != "mcap" {
            return Err(AnalysisError::NotABag {
                path: meta,
                reason: format!("storage `{storage}` is not supported (only mcap)"),
            });
        }
        if let Some(list) = info["relative_file_paths"].as_sequence() {
            for f in list.iter().filter_map(|f| f.as_str()) {
                let p = path.join(f);
                if p.is_file() {
                    files.push(p);
                }
            }
        }
    }
    if files.is_empty() {
        // no metadata (e.g. a crashed recording before reindex): every .mcap in the folder
        let rd = std::fs::read_dir(path).map_err(|e| AnalysisError::io(path, "read folder", e))?;
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().and_then(|s| s.to_str()) == Some("mcap") {
                files.push(p);
            }
        }
        files.sort();
    }
    if files.is_empty() {
        return Err(AnalysisError::NotABag {
            path: path.into(),
            reason: "no .mcap file (neither listed in metadata.yaml nor in the folder)".into(),
        });
    }
    Ok(files)
}

impl Recording {
    /// Reads a bag folder or a bare `.mcap` file.
    pub fn read(path: impl AsRef<Path>) -> Result<Recording, AnalysisError> {
        let path = path.as_ref();
        let files = mcap_files(path)?;
        let mut rec = Recording {
            source: path.to_path_buf(),
            files: files.clone(),
            ..Default::default()
        };
        let mut counts: BTreeMap<String, (String, u64)> = BTreeMap::new();
        for file in &files {
            let bytes = std::fs::read(file).map_err(|e| AnalysisError::io(file, "read", e))?;
            let stream = mcap::MessageStream::new(&bytes).map_err(|e| AnalysisError::Mcap {
                path: file.clone(),
                reason: e.to_string(),
            })?;
            for (n, m) in stream.enumerate() {
                let m = match m {
                    Ok(m) => m,
                    Err(e) => {
                        if n == 0 {
                            return Err(AnalysisError::Mcap {
                                path: file.clone(),
                                reason: e.to_string(),
                            });
                        }
                        rec.warnings.push(format!(
                            "{}: stream ended after {n} messages: {e} (truncated recording?)",
                            file.display()
                        ));
                        break;
                    }
                };
                let topic = m.channel.topic.clone();
                let type_name = m
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| canonical_type(&s.name))
                    .unwrap_or_default();
                let e = counts
                    .entry(topic.clone())
                    .or_insert_with(|| (type_name.clone(), 0));
                e.1 += 1;
                let (kind, expected) = classify(&topic);
                let Some(expected) = expected else { continue };
                if type_name != expected {
                    if e.1 == 1 {
                        rec.warnings.push(format!(
                            "{}: topic {topic} has type `{type_name}`, expected `{expected}`: ignored",
                            file.display()
                        ));
                    }
                    continue;
                }
                if m.channel.message_encoding != "cdr" {
                    return Err(AnalysisError::Topic {
                        path: file.clone(),
                        topic,
                        reason: format!(
                            "message encoding `{}` (only cdr is supported)",
                            m.channel.message_encoding
                        ),
                    });
                }
                rec.decode(file, &topic, kind, &m.data, m.log_time as i64)?;
            }
        }
        rec.topics = counts
            .into_iter()
            .map(|(name, (type_name, count))| TopicSummary {
                name,
                type_name,
                count,
            })
            .collect();
        rec.sort();
        Ok(rec)
    }

    fn arm(&mut self, ns: &str) -> &mut ArmRecording {
        self.arms
            .entry(ns.to_string())
            .or_insert_with(|| ArmRecording {
                name: ns.to_string(),
                ..Default::default()
            })
    }

    fn decode(
        &mut self,
        file: &Path,
        topic: &str,
        kind: Kind,
        data: &[u8],
        log_time: Nanos,
    ) -> Result<(), AnalysisError> {
        fn de<T: RosMessage>(file: &Path, topic: &str, data: &[u8]) -> Result<T, AnalysisError> {
            coop_msgs::from_cdr(data).map_err(|e| AnalysisError::Topic {
                path: file.into(),
                topic: topic.into(),
                reason: format!("CDR decoding failed: {e}"),
            })
        }
        let truth = matches!(kind, Kind::GroundTruth(_));
        match kind {
            Kind::Wrench(ns) => {
                let m: WrenchStamped = de(file, topic, data)?;
                let v = wrench6(&m);
                let a = self.arm(&ns);
                a.wrench.push((m.header.stamp.to_nanos(), v));
                if a.wrench_frame.is_empty() {
                    a.wrench_frame = m.header.frame_id;
                }
            }
            Kind::SensorOffset(ns) => {
                let m: WrenchStamped = de(file, topic, data)?;
                let v = wrench6(&m);
                self.arm(&ns)
                    .sensor_offset
                    .push((m.header.stamp.to_nanos(), v));
            }
            Kind::JointStates(ns) => {
                let m: JointState = de(file, topic, data)?;
                self.arm(&ns)
                    .joint_states
                    .push((m.header.stamp.to_nanos(), m.position));
            }
            Kind::EePose(ns) => {
                let m: PoseStamped = de(file, topic, data)?;
                let a = self.arm(&ns);
                a.ee_pose
                    .push((m.header.stamp.to_nanos(), pose_to_iso(&m.pose)));
                if a.ee_frame.is_empty() {
                    a.ee_frame = m.header.frame_id;
                }
            }
            Kind::JointReference(ns) => {
                let m: JointTrajectory = de(file, topic, data)?;
                if let Some(p) = m.points.into_iter().next() {
                    self.arm(&ns)
                        .joint_reference
                        .push((m.header.stamp.to_nanos(), p.positions));
                }
            }
            Kind::Odom(ns) | Kind::GroundTruth(ns) => {
                let m: Odometry = de(file, topic, data)?;
                let t = &m.twist.twist;
                let v = Vector6::new(
                    t.linear.x,
                    t.linear.y,
                    t.linear.z,
                    t.angular.x,
                    t.angular.y,
                    t.angular.z,
                );
                // odometry into `odometry` for now; sort() makes it the platform's series when no
                // ground truth came
                let series = if truth {
                    &mut self.platforms
                } else {
                    &mut self.odometry
                };
                series.entry(ns).or_default().push((
                    m.header.stamp.to_nanos(),
                    pose_to_iso(&m.pose.pose),
                    v,
                ));
            }
            Kind::ObjectPose => {
                let m: PoseStamped = de(file, topic, data)?;
                self.object_pose
                    .push((m.header.stamp.to_nanos(), pose_to_iso(&m.pose)));
            }
            Kind::ObjectDesiredPose => {
                let m: PoseStamped = de(file, topic, data)?;
                self.object_desired_pose
                    .push((m.header.stamp.to_nanos(), pose_to_iso(&m.pose)));
            }
            Kind::ObjectDesiredTwist => {
                let m: TwistStamped = de(file, topic, data)?;
                let t = &m.twist;
                self.object_desired_twist.push((
                    m.header.stamp.to_nanos(),
                    Vector6::new(
                        t.linear.x,
                        t.linear.y,
                        t.linear.z,
                        t.angular.x,
                        t.angular.y,
                        t.angular.z,
                    ),
                ));
            }
            Kind::InternalWrench => {
                let m: InternalWrenchArray = de(file, topic, data)?;
                self.internal_wrench.push((m.header.stamp.to_nanos(), m));
            }
            Kind::TeamStatus => {
                let m: TeamStatus = de(file, topic, data)?;
                // the status is stamped with t_s; keep the receive order by log time
                self.team_status.push((log_time, m));
            }
            Kind::Tf => {
                let m: TFMessage = de(file, topic, data)?;
                for t in m.transforms {
                    let tr = &t.transform;
                    let iso = pose_to_iso(&Pose {
                        position: coop_msgs::geometry_msgs::Point::new(
                            tr.translation.x,
                            tr.translation.y,
                            tr.translation.z,
                        ),
                        orientation: tr.rotation.clone(),
                    });
                    let s = self.tf.entry(t.child_frame_id.clone()).or_default();
                    s.parent = t.header.frame_id.clone();
                    s.samples.push((t.header.stamp.to_nanos(), iso));
                }
            }
            Kind::Other => {}
        }
        Ok(())
    }

    /// Sorts every series by time and drops exact duplicates of a step (resent messages).
    fn sort(&mut self) {
        fn dedup<T>(v: &mut Vec<(Nanos, T)>) {
            v.sort_by_key(|x| x.0);
            v.dedup_by_key(|x| x.0);
        }
        for a in self.arms.values_mut() {
            dedup(&mut a.wrench);
            dedup(&mut a.joint_states);
            dedup(&mut a.ee_pose);
            dedup(&mut a.joint_reference);
            dedup(&mut a.sensor_offset);
        }
        // a platform without a recorded ground truth: its odometry is the best truth there is
        let reported: Vec<String> = self.odometry.keys().cloned().collect();
        for ns in reported {
            if !self.platforms.contains_key(&ns) {
                let o = self.odometry.remove(&ns).unwrap_or_default();
                self.platforms.insert(ns, o);
            }
        }
        for p in self
            .platforms
            .values_mut()
            .chain(self.odometry.values_mut())
        {
            p.sort_by_key(|x| x.0);
            p.dedup_by_key(|x| x.0);
        }
        dedup(&mut self.object_pose);
        dedup(&mut self.object_desired_pose);
        dedup(&mut self.object_desired_twist);
        dedup(&mut self.internal_wrench);
        self.team_status.sort_by_key(|x| x.0);
        for s in self.tf.values_mut() {
            dedup(&mut s.samples);
        }
    }

    /// Start of the trajectory t_s: the header stamp of the first RUNNING team status; else the
    /// first step with a non-zero desired twist; else the first wrench sample. Returns the time
    /// and how it was found.
    pub fn trajectory_start(&self) -> Option<(Nanos, &'static str)> {
        if let Some((_, s)) = self
            .team_status
            .iter()
            .find(|(_, s)| s.state == TeamStatus::RUNNING)
        {
            return Some((s.header.stamp.to_nanos(), "team_status"));
        }
        if let Some((t, _)) = self
            .object_desired_twist
            .iter()
            .find(|(_, v)| v.norm() > 1e-9)
        {
            return Some((*t, "desired_twist"));
        }
        self.arms
            .values()
            .filter_map(|a| a.wrench.first().map(|w| w.0))
            .min()
            .map(|t| (t, "first_sample"))
    }

    /// Median step of the wrench stamps of the first arm (seconds).
    pub fn sample_period(&self) -> Option<f64> {
        let a = self.arms.values().find(|a| a.wrench.len() > 2)?;
        let mut d: Vec<i64> = a.wrench.windows(2).map(|w| w[1].0 - w[0].0).collect();
        d.sort_unstable();
        Some(d[d.len() / 2] as f64 * 1e-9)
    }
}

/// Looks a time up in a sorted series: exact match, else the nearest sample within `tol` ns.
pub fn lookup<T>(series: &[(Nanos, T)], t: Nanos, tol: Nanos) -> Option<&T> {
    let i = series.partition_point(|x| x.0 < t);
    let mut best: Option<(Nanos, &T)> = None;
    for j in [i.wrapping_sub(1), i] {
        if let Some((tj, v)) = series.get(j) {
            let d = (tj - t).abs();
            if d <= tol && best.is_none_or(|b| d < b.0) {
                best = Some((d, v));
            }
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classify_topics() {
        assert_eq!(classify("/arm3/wrench").0, Kind::Wrench("arm3".into()));
        assert_eq!(
            classify("/platform1/ground_truth").0,
            Kind::GroundTruth("platform1".into())
        );
        assert_eq!(
            classify("/arm3/sensor_offset").0,
            Kind::SensorOffset("arm3".into())
        );
        let s = [(10, 'a'), (20, 'b')];
        assert_eq!(
            [5, 10, 15, 20, 99].map(|t| in_force_at(&s, t).copied()),
            [None, Some('a'), Some('a'), Some('b'), Some('b')]
        );
        assert_eq!(
            classify("/platform2/odom").0,
            Kind::Odom("platform2".into())
        );
        assert_eq!(classify("/object/pose").0, Kind::ObjectPose);
        assert_eq!(classify("/rosout").0, Kind::Other);
        assert_eq!(classify("/a/b/c").0, Kind::Other);
        assert_eq!(
            canonical_type("geometry_msgs/Pose"),
            "geometry_msgs/msg/Pose"
        );
        assert_eq!(
            canonical_type("geometry_msgs/msg/Pose"),
            "geometry_msgs/msg/Pose"
        );
    }

    #[test]
    fn lookup_nearest() {
        let s = vec![(0i64, 'a'), (10, 'b'), (20, 'c')];
        assert_eq!(lookup(&s, 10, 0), Some(&'b'));
        assert_eq!(lookup(&s, 14, 5), Some(&'b'));
        assert_eq!(lookup(&s, 16, 5), Some(&'c'));
        assert_eq!(lookup(&s, 15, 4), None);
        assert_eq!(lookup(&s, 100, 5), None);
    }

    #[test]
    fn missing_bag_is_a_clear_error() {
        let e = Recording::read("/nonexistent/bag").unwrap_err().to_string();
        assert!(
            e.contains("/nonexistent/bag") && e.contains("no such"),
            "{e}"
        );
    }
}

//! What the markers show, kept from the inputs: each arm's newest internal force and grasp point, the
//! two paths and the team status. Bad input (a non-finite wrench, grasp point or pose) is skipped and
//! counted, never drawn. [`Scene::fill`] writes the whole `MarkerArray` into a kept message.

use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Point, PoseStamped, Vector3, Wrench};
use coop_msgs::msg::{InternalWrenchArray, TeamStatus};
use coop_msgs::visualization_msgs::{Marker, MarkerArray};

use crate::markers::{self, ns, Style};
use crate::path::PathTrace;

/// Which object path a pose belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// `/object/desired_pose`: x_obj,d.
    Desired,
    /// `/object/pose`: the object's actual pose.
    Actual,
}

/// Inputs skipped (never drawn).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Arm entries of `/object/internal_wrench` with a non-finite internal wrench or grasp point.
    pub bad_wrenches: u64,
    /// Poses with a non-finite position or orientation.
    pub bad_poses: u64,
}

/// One arm's newest internal force.
#[derive(Debug, Clone, Default)]
struct ArmForce {
    /// Has a finite entry come for this arm yet?
    known: bool,
    arm_id: u32,
    grasp_point: Point,
    force: Vector3,
}

/// The newest team status.
#[derive(Debug, Clone, Default)]
struct Status {
    known: bool,
    state: u8,
    reason: String,
}

/// The scene to draw.
#[derive(Debug, Clone)]
pub struct Scene {
    style: Style,
    arms: Vec<ArmForce>,
    desired: PathTrace,
    actual: PathTrace,
    status: Status,
    counts: Counts,
    fresh: bool,
}

fn finite3(x: f64, y: f64, z: f64) -> bool {
    x.is_finite() && y.is_finite() && z.is_finite()
}

fn finite_wrench(w: &Wrench) -> bool {
    finite3(w.force.x, w.force.y, w.force.z) && finite3(w.torque.x, w.torque.y, w.torque.z)
}

impl Scene {
    /// An empty scene: paths of at most `max_points`, a new point after `min_spacing` m of motion.
    pub fn new(style: Style, min_spacing: f64, max_points: usize) -> Scene {
        Scene {
            style,
            arms: Vec::new(),
            desired: PathTrace::new(min_spacing, max_points),
            actual: PathTrace::new(min_spacing, max_points),
            status: Status::default(),
            counts: Counts::default(),
            // the outline alone is worth a first publication
            fresh: true,
        }
    }

    /// Each arm's internal force f_int,i and grasp point rho_i of one `/object/internal_wrench`
    /// message; an entry with a non-finite value is skipped (that arm keeps its last arrow) and counted.
    pub fn on_internal_wrench(&mut self, m: &InternalWrenchArray) {
        if self.arms.len() != m.arms.len() {
            self.arms.resize_with(m.arms.len(), ArmForce::default);
        }
        for (a, e) in self.arms.iter_mut().zip(&m.arms) {
            let g = &e.grasp_point;
            if !finite_wrench(&e.internal) || !finite3(g.x, g.y, g.z) {
                self.counts.bad_wrenches += 1;
                continue;
            }
            a.known = true;
            a.arm_id = e.arm_id;
            a.grasp_point = g.clone();
            a.force = e.internal.force.clone();
            self.fresh = true;
        }
    }

    /// A pose of the desired or the actual object path: a new point after `min_spacing` of motion;
    /// a non-finite pose is skipped and counted.
    pub fn on_pose(&mut self, which: Path, m: &PoseStamped) {
        let (p, q) = (&m.pose.position, &m.pose.orientation);
        if !(finite3(p.x, p.y, p.z) && finite3(q.x, q.y, q.z) && q.w.is_finite()) {
            self.counts.bad_poses += 1;
            return;
        }
        let path = match which {
            Path::Desired => &mut self.desired,
            Path::Actual => &mut self.actual,
        };
        if path.offer(&m.header.frame_id, p) {
            self.fresh = true;
        }
    }

    /// The team status (new when its state or reason changed: the 50 ms heartbeat repeats it).
    pub fn on_status(&mut self, m: &TeamStatus) {
        let s = &mut self.status;
        if s.known && s.state == m.state && s.reason == m.reason {
            return;
        }
        s.known = true;
        s.state = m.state;
        s.reason.clone_from(&m.reason);
        self.fresh = true;
    }

    /// Has an input brought something new since the last [`Scene::fill`]?
    pub fn is_fresh(&self) -> bool {
        self.fresh
    }

    /// The inputs skipped so far.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// Writes every marker into `out`, stamped `stamp`, in a stable order: the outline, one arrow per
    /// arm heard, the desired and the actual path (from 2 points), the status (once heard).
    pub fn fill(&mut self, stamp: &Time, out: &mut MarkerArray) {
        let paths = [
            (&self.desired, ns::DESIRED_PATH, crate::color::DESIRED_PATH),
            (&self.actual, ns::ACTUAL_PATH, crate::color::ACTUAL_PATH),
        ];
        let n = 1
            + self.arms.iter().filter(|a| a.known).count()
            + paths.iter().filter(|(p, _, _)| p.len() >= 2).count()
            + usize::from(self.status.known);
        out.markers.resize_with(n, Marker::default);
        let mut slots = out.markers.iter_mut();
        let mut next = || slots.next().expect("sized above");
        markers::object_outline(next(), stamp, &self.style);
        for a in self.arms.iter().filter(|a| a.known) {
            markers::internal_force(
                next(),
                stamp,
                a.arm_id,
                &a.grasp_point,
                &a.force,
                &self.style,
            );
        }
        for (p, namespace, color) in paths {
            if p.len() >= 2 {
                markers::path(next(), stamp, namespace, p, color, &self.style);
            }
        }
        if self.status.known {
            markers::status(
                next(),
                stamp,
                self.status.state,
                &self.status.reason,
                &self.style,
            );
        }
        self.fresh = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_msgs::msg::InternalWrench;

    fn iw(forces: &[[f64; 3]]) -> InternalWrenchArray {
        InternalWrenchArray {
            arms: forces
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let mut e = InternalWrench {
                        arm_id: i as u32 + 1,
                        arm_name: format!("arm{}", i + 1),
                        grasp_point: Point {
                            x: 0.39,
                            y: if i % 2 == 0 { -0.24 } else { 0.24 },
                            z: 0.0,
                        },
                        ..Default::default()
                    };
                    e.internal.force = Vector3::new(f[0], f[1], f[2]);
                    e
                })
                .collect(),
            ..Default::default()
        }
    }

    fn pose(x: f64) -> PoseStamped {
        let mut p = PoseStamped::default();
        p.header.frame_id = "world".into();
        p.pose.position.x = x;
        p
    }

    fn kinds(a: &MarkerArray) -> Vec<(String, i32, i32)> {
        a.markers
            .iter()
            .map(|m| (m.ns.clone(), m.id, m.r#type))
            .collect()
    }

    fn scene() -> Scene {
        let p = crate::parameters::Params::default();
        Scene::new(
            Style::default(),
            p.path.min_spacing,
            p.path.max_points as usize,
        )
    }

    #[test]
    fn at_first_only_the_outline_then_every_kind_in_a_stable_order() {
        let mut s = scene();
        let mut out = MarkerArray::default();
        assert!(s.is_fresh(), "the outline is the first news");
        s.fill(&Time::default(), &mut out);
        assert_eq!(kinds(&out), [("object".to_string(), 0, Marker::LINE_LIST)]);
        assert!(!s.is_fresh());
        s.on_internal_wrench(&iw(&[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]));
        for k in 0..3 {
            s.on_pose(Path::Desired, &pose(0.01 * k as f64));
            s.on_pose(Path::Actual, &pose(0.01 * k as f64));
        }
        s.on_status(&TeamStatus {
            state: TeamStatus::RUNNING,
            ..Default::default()
        });
        assert!(s.is_fresh());
        s.fill(&Time::default(), &mut out);
        assert_eq!(
            kinds(&out),
            [
                ("object".to_string(), 0, Marker::LINE_LIST),
                ("internal_force".to_string(), 1, Marker::ARROW),
                ("internal_force".to_string(), 2, Marker::ARROW),
                ("desired_path".to_string(), 0, Marker::LINE_STRIP),
                ("actual_path".to_string(), 0, Marker::LINE_STRIP),
                ("status".to_string(), 0, Marker::TEXT_VIEW_FACING),
            ]
        );
        assert_eq!(out.markers[3].points.len(), 3);
        assert_eq!(out.markers[5].text, "RUNNING");
    }

    #[test]
    fn a_non_finite_wrench_or_grasp_point_is_skipped_and_counted_never_drawn() {
        let mut s = scene();
        let mut out = MarkerArray::default();
        s.on_internal_wrench(&iw(&[[1.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]]));
        assert_eq!(s.counts().bad_wrenches, 1);
        s.fill(&Time::default(), &mut out);
        let arrows = |out: &MarkerArray| -> Vec<i32> {
            out.markers
                .iter()
                .filter(|m| m.ns == "internal_force")
                .map(|m| m.id)
                .collect()
        };
        assert_eq!(arrows(&out), [1], "arm 2 never drawn");
        // later: an infinite force (arm 1) and a NaN grasp point (arm 2), then a NaN torque at each
        let mut bad = iw(&[[f64::INFINITY, 0.0, 0.0], [0.0, 3.0, 0.0]]);
        bad.arms[1].grasp_point.y = f64::NAN;
        s.on_internal_wrench(&bad);
        let mut torque = iw(&[[5.0, 0.0, 0.0], [0.0, 5.0, 0.0]]);
        torque.arms[0].internal.torque.z = f64::NAN;
        torque.arms[1].internal.torque.x = f64::NAN;
        s.on_internal_wrench(&torque);
        assert_eq!(s.counts().bad_wrenches, 5);
        assert!(!s.is_fresh(), "nothing new to draw");
        s.fill(&Time::default(), &mut out);
        assert_eq!(arrows(&out), [1], "arm 2 still never drawn");
        let tip = &out.markers[1].points[1];
        assert_eq!(
            (tip.x, tip.y),
            (0.39 + 0.01, -0.24),
            "arm 1 keeps its last finite arrow (1 N in x)"
        );
        for m in &out.markers {
            assert!(
                m.points.iter().all(|p| finite3(p.x, p.y, p.z)),
                "{} {}",
                m.ns,
                m.id
            );
        }
    }

    #[test]
    fn a_non_finite_pose_is_skipped_and_counted() {
        let mut s = scene();
        s.on_pose(Path::Actual, &pose(0.0));
        s.on_pose(Path::Actual, &pose(f64::NAN));
        let mut q = pose(1.0);
        q.pose.orientation.w = f64::NAN;
        s.on_pose(Path::Desired, &q);
        assert_eq!(s.counts().bad_poses, 2);
        s.on_pose(Path::Actual, &pose(0.1));
        let mut out = MarkerArray::default();
        s.fill(&Time::default(), &mut out);
        let path: Vec<f64> = out.markers[1].points.iter().map(|p| p.x).collect();
        assert_eq!(out.markers[1].ns, "actual_path");
        assert_eq!(path, [0.0, 0.1]);
        assert_eq!(
            out.markers.len(),
            2,
            "no desired path: its one pose was bad"
        );
    }

    #[test]
    fn the_status_heartbeat_is_not_news_a_change_is() {
        let mut s = scene();
        let mut out = MarkerArray::default();
        s.fill(&Time::default(), &mut out);
        let st = TeamStatus {
            state: TeamStatus::STOPPED,
            reason: "duration reached".into(),
            ..Default::default()
        };
        s.on_status(&st);
        assert!(s.is_fresh());
        s.fill(&Time::default(), &mut out);
        s.on_status(&st);
        assert!(!s.is_fresh(), "the same status again");
        s.on_status(&TeamStatus {
            reason: "operator".into(),
            ..st.clone()
        });
        assert!(s.is_fresh(), "a new reason");
        s.fill(&Time::default(), &mut out);
        assert_eq!(out.markers.last().unwrap().text, "STOPPED: operator");
    }

    #[test]
    fn a_pose_that_did_not_move_min_spacing_is_not_news() {
        let mut s = scene();
        let mut out = MarkerArray::default();
        s.on_pose(Path::Actual, &pose(0.0));
        s.fill(&Time::default(), &mut out);
        s.on_pose(Path::Actual, &pose(0.001));
        assert!(!s.is_fresh());
        s.on_pose(Path::Actual, &pose(0.006));
        assert!(s.is_fresh());
    }
}

//! The markers of the team, each written into a kept `visualization_msgs/Marker` (its strings and
//! vectors keep their capacity: rebuilding one allocates nothing once it has its sizes). Namespaces
//! and ids are stable, so each publication replaces the previous one in the viewer:
//!
//! | ns | id | type | frame | what |
//! | --- | --- | --- | --- | --- |
//! | `object` | 0 | LINE_LIST | `object` (frame-locked) | the object frame's outline, `size` around its origin |
//! | `internal_force` | arm_id | ARROW | `object` (frame-locked) | f_int,i (24) from the grasp point rho_i |
//! | `desired_path` | 0 | LINE_STRIP | the poses' (`world`) | the desired object positions |
//! | `actual_path` | 0 | LINE_STRIP | the poses' (`world`) | the actual object positions |
//! | `status` | 0 | TEXT_VIEW_FACING | `object` (frame-locked) | the team state and its reason |

use coop_graph::frames;
use coop_msgs::builtin_interfaces::{Duration, Time};
use coop_msgs::geometry_msgs::{Point, Pose, Vector3};
use coop_msgs::msg::TeamStatus;
use coop_msgs::std_msgs::ColorRGBA;
use coop_msgs::visualization_msgs::Marker;

use crate::color::{force_color, state_color};
use crate::path::PathTrace;

/// The namespaces, one per kind of marker.
pub mod ns {
    pub const OBJECT: &str = "object";
    pub const INTERNAL_FORCE: &str = "internal_force";
    pub const DESIRED_PATH: &str = "desired_path";
    pub const ACTUAL_PATH: &str = "actual_path";
    pub const STATUS: &str = "status";
}

/// Sizes and scales of the drawing (the node's parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// The object frame's outline (x, y), m.
    pub object_size: [f64; 2],
    /// Width of the outline and the paths, m.
    pub line_width: f64,
    /// Arrow length per newton, m/N.
    pub force_scale: f64,
    /// The force drawn red, N.
    pub force_color_max: f64,
    /// Arrow shaft diameter, head diameter, head length (0: the viewer's default), m.
    pub shaft_diameter: f64,
    pub head_diameter: f64,
    pub head_length: f64,
    /// Status text height and its height above the object frame's origin, m.
    pub status_height: f64,
    pub status_offset: f64,
}

fn set(s: &mut String, v: &str) {
    s.clear();
    s.push_str(v);
}

/// Sets what every marker of this node sets (header, ns, id, type, ADD, identity pose, forever) and
/// empties its points, colours and text; the rest (texture, mesh) stays empty.
fn begin(m: &mut Marker, stamp: &Time, frame_id: &str, ns: &str, id: i32, kind: i32) {
    m.header.stamp = stamp.clone();
    set(&mut m.header.frame_id, frame_id);
    set(&mut m.ns, ns);
    m.id = id;
    m.r#type = kind;
    m.action = Marker::ADD;
    m.pose = Pose::default();
    m.scale = Vector3::default();
    m.lifetime = Duration::default();
    m.frame_locked = false;
    m.points.clear();
    m.colors.clear();
    m.text.clear();
}

/// The object frame's outline: a LINE_LIST rectangle of `size` (x, y) centred on the origin of the
/// `object` frame (frame-locked: it moves with the object's /tf), 4 edges as 8 points.
pub fn object_outline(m: &mut Marker, stamp: &Time, style: &Style) {
    begin(m, stamp, frames::OBJECT, ns::OBJECT, 0, Marker::LINE_LIST);
    m.frame_locked = true;
    m.scale.x = style.line_width;
    m.color = crate::color::OUTLINE;
    let (a, b) = (0.5 * style.object_size[0], 0.5 * style.object_size[1]);
    let corners = [(a, b), (-a, b), (-a, -b), (a, -b)];
    for (i, &from) in corners.iter().enumerate() {
        for (x, y) in [from, corners[(i + 1) % 4]] {
            m.points.push(Point { x, y, z: 0.0 });
        }
    }
}

/// One arm's internal force f_int,i: an ARROW in the `object` frame from the grasp point rho_i to
/// rho_i + force_scale f_int,i (the points form: scale = shaft diameter, head diameter, head length),
/// coloured by |f_int,i| ([`force_color`]); id = the arm's index i.
pub fn internal_force(
    m: &mut Marker,
    stamp: &Time,
    arm_id: u32,
    grasp_point: &Point,
    force: &Vector3,
    style: &Style,
) {
    begin(
        m,
        stamp,
        frames::OBJECT,
        ns::INTERNAL_FORCE,
        arm_id as i32,
        Marker::ARROW,
    );
    m.frame_locked = true;
    m.scale = Vector3::new(style.shaft_diameter, style.head_diameter, style.head_length);
    let norm = (force.x * force.x + force.y * force.y + force.z * force.z).sqrt();
    m.color = force_color(norm, style.force_color_max);
    let k = style.force_scale;
    m.points.push(grasp_point.clone());
    m.points.push(Point {
        x: grasp_point.x + k * force.x,
        y: grasp_point.y + k * force.y,
        z: grasp_point.z + k * force.z,
    });
}

/// A path as a LINE_STRIP of its points in its frame (the pose messages' frame).
pub fn path(
    m: &mut Marker,
    stamp: &Time,
    namespace: &str,
    path: &PathTrace,
    color: ColorRGBA,
    style: &Style,
) {
    begin(m, stamp, path.frame_id(), namespace, 0, Marker::LINE_STRIP);
    m.scale.x = style.line_width;
    m.color = color;
    m.points.extend(path.points().cloned());
}

/// The name of a team state (`coop_msgs/msg/TeamStatus` constants).
pub fn state_name(state: u8) -> &'static str {
    match state {
        TeamStatus::WAITING => "WAITING",
        TeamStatus::RUNNING => "RUNNING",
        TeamStatus::HOLDING => "HOLDING",
        TeamStatus::STOPPED => "STOPPED",
        _ => "UNKNOWN",
    }
}

/// The team status: a TEXT_VIEW_FACING `status_offset` above the `object` frame's origin, "STATE" or
/// "STATE: reason", coloured by the state.
pub fn status(m: &mut Marker, stamp: &Time, state: u8, reason: &str, style: &Style) {
    begin(
        m,
        stamp,
        frames::OBJECT,
        ns::STATUS,
        0,
        Marker::TEXT_VIEW_FACING,
    );
    m.frame_locked = true;
    m.pose.position.z = style.status_offset;
    m.scale.z = style.status_height;
    m.color = state_color(state);
    m.text.push_str(state_name(state));
    if !reason.is_empty() {
        m.text.push_str(": ");
        m.text.push_str(reason);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stamp() -> Time {
        Time {
            sec: 3,
            nanosec: 50_000_000,
        }
    }

    fn xyz(p: &Point) -> [f64; 3] {
        [p.x, p.y, p.z]
    }

    #[test]
    fn the_outline_is_the_rectangle_of_size_around_the_object_origin() {
        let mut m = Marker::default();
        let style = Style::default();
        object_outline(&mut m, &stamp(), &style);
        assert_eq!(
            (m.r#type, m.ns.as_str(), m.id),
            (Marker::LINE_LIST, "object", 0)
        );
        assert_eq!(m.header.frame_id, "object");
        assert!(m.frame_locked);
        assert_eq!(m.points.len(), 8, "4 edges, 2 points each");
        let corners = [[0.6, 0.4], [-0.6, 0.4], [-0.6, -0.4], [0.6, -0.4]];
        for (e, pair) in m.points.chunks(2).enumerate() {
            let (a, b) = (corners[e], corners[(e + 1) % 4]);
            assert_eq!(xyz(&pair[0]), [a[0], a[1], 0.0], "edge {e} start");
            assert_eq!(xyz(&pair[1]), [b[0], b[1], 0.0], "edge {e} end");
        }
        // every corner of the 1.20 m x 0.80 m frame is at +-size/2, each in two edges
        for c in corners {
            let n = m
                .points
                .iter()
                .filter(|p| xyz(p) == [c[0], c[1], 0.0])
                .count();
            assert_eq!(n, 2, "corner {c:?}");
        }
        assert_eq!(m.scale.x, style.line_width);
        assert_eq!(m.pose.orientation.w, 1.0);
    }

    #[test]
    fn an_arrow_goes_from_the_grasp_point_to_the_grasp_point_plus_scale_times_the_force() {
        let mut m = Marker::default();
        let style = Style {
            force_scale: 0.01,
            ..Style::default()
        };
        let rho = Point {
            x: -0.39,
            y: -0.28,
            z: 0.0,
        };
        let f = Vector3::new(12.0, -4.0, 3.0);
        internal_force(&mut m, &stamp(), 3, &rho, &f, &style);
        assert_eq!(m.r#type, Marker::ARROW);
        assert_eq!((m.ns.as_str(), m.id), ("internal_force", 3));
        assert_eq!(m.header.frame_id, "object");
        assert!(m.frame_locked);
        assert_eq!(m.points.len(), 2);
        assert_eq!(xyz(&m.points[0]), [-0.39, -0.28, 0.0], "from rho_i exactly");
        let tip = xyz(&m.points[1]);
        for (got, want) in tip.iter().zip([-0.39 + 0.12, -0.28 - 0.04, 0.03]) {
            assert!((got - want).abs() < 1e-15, "rho + 0.01 m/N * f: {tip:?}");
        }
        assert_eq!(
            (m.scale.x, m.scale.y, m.scale.z),
            (0.015, 0.03, 0.04),
            "shaft, head diameter, head length"
        );
        // |f| = 13 N of 40 N: between green and yellow
        let s = 13.0 / 40.0;
        assert_eq!(
            (m.color.r, m.color.g, m.color.b),
            ((2.0 * s) as f32, 1.0, 0.0)
        );
    }

    #[test]
    fn arrow_colours_at_zero_at_half_and_above_the_maximum() {
        let mut m = Marker::default();
        let style = Style::default();
        let rho = Point::default();
        for (f, rgb) in [
            (0.0, (0.0, 1.0, 0.0)),
            (20.0, (1.0, 1.0, 0.0)),
            (55.0, (1.0, 0.0, 0.0)),
        ] {
            internal_force(
                &mut m,
                &stamp(),
                1,
                &rho,
                &Vector3::new(0.0, f, 0.0),
                &style,
            );
            assert_eq!((m.color.r, m.color.g, m.color.b), rgb, "{f} N");
        }
        // a zero force is a zero-length arrow at the grasp point
        internal_force(&mut m, &stamp(), 1, &rho, &Vector3::default(), &style);
        assert_eq!(m.points[0], m.points[1]);
    }

    #[test]
    fn a_path_is_a_line_strip_of_its_points_in_its_frame() {
        let mut t = PathTrace::new(0.0, 10);
        for i in 0..3 {
            t.offer(
                "world",
                &Point {
                    x: i as f64,
                    y: 0.5,
                    z: 1.0,
                },
            );
        }
        let mut m = Marker::default();
        path(
            &mut m,
            &stamp(),
            ns::ACTUAL_PATH,
            &t,
            crate::color::ACTUAL_PATH,
            &Style::default(),
        );
        assert_eq!(m.r#type, Marker::LINE_STRIP);
        assert_eq!(
            (m.ns.as_str(), m.header.frame_id.as_str()),
            ("actual_path", "world")
        );
        assert!(!m.frame_locked);
        let got: Vec<[f64; 3]> = m.points.iter().map(xyz).collect();
        assert_eq!(got, [[0.0, 0.5, 1.0], [1.0, 0.5, 1.0], [2.0, 0.5, 1.0]]);
    }

    #[test]
    fn the_status_text_names_the_state_and_the_reason() {
        let mut m = Marker::default();
        let style = Style::default();
        for (state, reason, text) in [
            (TeamStatus::WAITING, "", "WAITING"),
            (TeamStatus::RUNNING, "", "RUNNING"),
            (
                TeamStatus::HOLDING,
                "trajectory finished",
                "HOLDING: trajectory finished",
            ),
            (
                TeamStatus::STOPPED,
                "internal force 41.0 N at arm4",
                "STOPPED: internal force 41.0 N at arm4",
            ),
            (9, "", "UNKNOWN"),
        ] {
            status(&mut m, &stamp(), state, reason, &style);
            assert_eq!(m.text, text);
            assert_eq!(m.color, state_color(state));
        }
        assert_eq!(m.r#type, Marker::TEXT_VIEW_FACING);
        assert_eq!(
            (m.ns.as_str(), m.header.frame_id.as_str()),
            ("status", "object")
        );
        assert_eq!(m.pose.position.z, style.status_offset, "above the object");
        assert_eq!(m.scale.z, style.status_height);
    }

    #[test]
    fn a_kept_marker_reused_for_another_kind_keeps_nothing_of_the_last() {
        let mut m = Marker::default();
        let style = Style::default();
        object_outline(&mut m, &stamp(), &style);
        status(&mut m, &stamp(), TeamStatus::RUNNING, "", &style);
        assert!(m.points.is_empty());
        assert_eq!(m.scale.x, 0.0);
        object_outline(&mut m, &stamp(), &style);
        assert!(m.text.is_empty());
        assert_eq!(m.pose, Pose::default());
    }
}

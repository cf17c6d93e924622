//! A path of the object (desired or actual): its positions in one frame, a new point only after the
//! object moved `min_spacing` from the path's last point, at most `max_points` (the oldest dropped).

use std::collections::VecDeque;

use coop_msgs::geometry_msgs::Point;

/// The kept points of one path.
#[derive(Debug, Clone)]
pub struct PathTrace {
    points: VecDeque<Point>,
    frame_id: String,
    min_spacing: f64,
    max_points: usize,
}

impl PathTrace {
    /// An empty path (room for `max_points`, at least 2, reserved once).
    pub fn new(min_spacing: f64, max_points: usize) -> PathTrace {
        let max_points = max_points.max(2);
        PathTrace {
            points: VecDeque::with_capacity(max_points),
            frame_id: String::new(),
            min_spacing,
            max_points,
        }
    }

    /// Offers the object's position `p` in `frame_id`; true if it became the path's new last point.
    /// A position in another frame than the path's starts the path anew in that frame.
    pub fn offer(&mut self, frame_id: &str, p: &Point) -> bool {
        if self.frame_id != frame_id {
            self.points.clear();
            self.frame_id.clear();
            self.frame_id.push_str(frame_id);
        }
        if let Some(last) = self.points.back() {
            let d2 = (p.x - last.x).powi(2) + (p.y - last.y).powi(2) + (p.z - last.z).powi(2);
            if d2 < self.min_spacing * self.min_spacing {
                return false;
            }
        }
        if self.points.len() == self.max_points {
            self.points.pop_front();
        }
        self.points.push_back(p.clone());
        true
    }

    /// The points, oldest first.
    pub fn points(&self) -> impl ExactSizeIterator<Item = &Point> + '_ {
        self.points.iter()
    }

    /// How many points it holds.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Has it no point yet?
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The frame of its points (the pose messages' `header.frame_id`; empty before the first).
    pub fn frame_id(&self) -> &str {
        &self.frame_id
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, z: f64) -> Point {
        Point { x, y, z }
    }

    fn xs(t: &PathTrace) -> Vec<f64> {
        t.points().map(|q| q.x).collect()
    }

    #[test]
    fn a_new_point_only_after_min_spacing_of_motion_from_the_last_point() {
        let mut t = PathTrace::new(0.005, 100);
        assert!(t.offer("world", &p(0.0, 0.0, 0.0)), "the first point");
        assert!(!t.offer("world", &p(0.004, 0.0, 0.0)), "4 mm: too close");
        // 3 mm in x and 4.1 mm in y: 5.08 mm from the last point (measured from the last kept point,
        // not from the rejected one)
        assert!(t.offer("world", &p(0.003, 0.0041, 0.0)));
        assert!(!t.offer("world", &p(0.003, 0.0041, 0.0049)));
        assert!(t.offer("world", &p(0.003, 0.0041, 0.0051)));
        assert_eq!(t.len(), 3);
        assert_eq!(t.frame_id(), "world");
    }

    #[test]
    fn at_most_max_points_the_oldest_dropped() {
        let mut t = PathTrace::new(0.005, 4);
        for i in 0..10 {
            assert!(t.offer("world", &p(0.01 * i as f64, 0.0, 0.0)));
        }
        assert_eq!(t.len(), 4);
        let want = [0.06, 0.07, 0.08, 0.09];
        for (got, want) in xs(&t).iter().zip(want) {
            assert!((got - want).abs() < 1e-15, "{:?}", xs(&t));
        }
    }

    #[test]
    fn another_frame_starts_the_path_anew() {
        let mut t = PathTrace::new(0.0, 10);
        t.offer("world", &p(1.0, 0.0, 0.0));
        t.offer("world", &p(2.0, 0.0, 0.0));
        assert!(t.offer("map", &p(2.0, 0.0, 0.0)));
        assert_eq!((t.len(), t.frame_id()), (1, "map"));
    }

    #[test]
    fn zero_spacing_keeps_every_position() {
        let mut t = PathTrace::new(0.0, 10);
        for _ in 0..3 {
            assert!(t.offer("world", &p(1.0, 1.0, 1.0)));
        }
        assert_eq!(t.len(), 3);
    }
}

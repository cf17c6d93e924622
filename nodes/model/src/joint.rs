//! One-degree-of-freedom joints (Featherstone ch. 4.4, table 4.1): revolute and prismatic about/along a
//! unit axis expressed in the joint frame.

use crate::spatial::{Motion, Se3};
use nalgebra::{Matrix3, Vector3};

/// Joint type. URDF `continuous` is a revolute joint without position limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// A moving joint and the body it carries (the URDF child link plus everything fixed to it).
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Index of the parent joint (`None`: attached to the fixed base).
    pub parent: Option<usize>,
    /// Joint frame at q = 0 in the parent body's frame (the URDF `<origin>` composed with fixed joints).
    pub placement: Se3,
}

impl Joint {
    /// Placement of the child body in the parent body frame, `parent_M_child(q)`.
    #[inline(always)]
    pub fn parent_to_child(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                let a = &self.axis;
                let t = 1.0 - c;
                // Rodrigues: R = c I + s [a]x + (1 - c) a a^T
                let r = Matrix3::new(
                    c + t * a.x * a.x,
                    t * a.x * a.y - s * a.z,
                    t * a.x * a.z + s * a.y,
                    t * a.x * a.y + s * a.z,
                    c + t * a.y * a.y,
                    t * a.y * a.z - s * a.x,
                    t * a.x * a.z - s * a.y,
                    t * a.y * a.z + s * a.x,
                    c + t * a.z * a.z,
                );
                Se3 {
                    rot: self.placement.rot * r,
                    trans: self.placement.trans,
                }
            }
            JointKind::Prismatic => Se3 {
                rot: self.placement.rot,
                trans: self.placement.trans + self.placement.rot * (self.axis * q),
            },
        }
    }

    /// Motion subspace S (the joint's unit twist in the child body frame).
    #[inline(always)]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion {
                lin: Vector3::zeros(),
                ang: self.axis,
            },
            JointKind::Prismatic => Motion {
                lin: self.axis,
                ang: Vector3::zeros(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn revolute_matches_axis_angle() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let j = Joint {
            name: "j".into(),
            kind: JointKind::Revolute,
            axis,
            parent: None,
            placement: Se3::from_xyz_rpy([0.1, 0.2, 0.3], [0.2, 0.1, -0.4]),
        };
        let q = 0.77;
        let m = j.parent_to_child(q);
        let expected =
            j.placement.rot * Rotation3::from_axis_angle(&Unit::new_normalize(axis), q).matrix();
        assert!((m.rot - expected).norm() < 1e-14);
        assert_eq!(m.trans, j.placement.trans);
    }

    #[test]
    fn prismatic_moves_along_axis_in_parent() {
        let j = Joint {
            name: "p".into(),
            kind: JointKind::Prismatic,
            axis: Vector3::x(),
            parent: None,
            placement: Se3::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]),
        };
        let m = j.parent_to_child(0.5);
        assert!((m.trans - Vector3::new(1.0, 0.5, 0.0)).norm() < 1e-14);
    }
}

//! Spatial algebra with fixed-size types (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 2),
//! in Pinocchio's ordering: motions and forces are (linear; angular).
//!
//! Everything here is `Copy` and works on 3-vectors and 3x3 matrices: no 6x6 products where the
//! block structure makes them unnecessary.

use nalgebra::{
    Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3, Vector6,
};

/// Rigid transform `a_M_b` (rotation matrix + translation): maps coordinates in frame b to frame a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation `a_R_b`.
    pub rot: Matrix3<f64>,
    /// Position of b's origin in a.
    pub trans: Vector3<f64>,
}

impl Se3 {
    /// The identity transform.
    pub fn identity() -> Se3 {
        Se3 {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// From rotation and translation.
    pub fn new(rot: Matrix3<f64>, trans: Vector3<f64>) -> Se3 {
        Se3 { rot, trans }
    }

    /// URDF `<origin xyz rpy>`: R = Rz(yaw) Ry(pitch) Rx(roll).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Se3 {
        let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Se3 {
            rot: *rot.matrix(),
            trans: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// `self * other` (`a_M_b * b_M_c = a_M_c`).
    #[inline(always)]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rot: self.rot * other.rot,
            trans: self.rot * other.trans + self.trans,
        }
    }

    /// Inverse transform.
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// Transform a point of b into a.
    #[inline(always)]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.trans
    }

    /// Motion expressed in b -> expressed in a.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion {
            lin: self.rot * m.lin + self.trans.cross(&ang),
            ang,
        }
    }

    /// Motion expressed in a -> expressed in b.
    #[inline(always)]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rot.transpose();
        Motion {
            lin: rt * (m.lin - self.trans.cross(&m.ang)),
            ang: rt * m.ang,
        }
    }

    /// Force expressed in b -> expressed in a.
    #[inline(always)]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            lin,
            ang: self.rot * f.ang + self.trans.cross(&lin),
        }
    }

    /// 6x6 matrix acting on forces (linear; angular): `[R 0; [p]x R  R]`.
    pub fn force_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.trans) * self.rot));
        x
    }

    /// `X* I X*^T` for a 6x6 (articulated) inertia `ia` expressed in b, i.e. the same inertia expressed
    /// in a (Featherstone eq. 2.66), with 3x3 blocks instead of two 6x6 products.
    #[inline(always)]
    pub fn transform_inertia_matrix(&self, ia: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.rot;
        let rt = r.transpose();
        let a = r * ia.fixed_view::<3, 3>(0, 0) * rt;
        let b = r * ia.fixed_view::<3, 3>(0, 3) * rt;
        let c = r * ia.fixed_view::<3, 3>(3, 3) * rt;
        let p = skew(&self.trans);
        // [[I 0] [P I]] [[A B] [B^T C]] [[I -P] [0 I]]  (P^T = -P)
        let ap = a * p;
        let tr = b - ap;
        let bt = b.transpose();
        let br = c - p * ap + p * b - bt * p;
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr.transpose());
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&br);
        x
    }

    /// As an nalgebra isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let r = Rotation3::from_matrix_unchecked(self.rot);
        Isometry3::from_parts(
            Translation3::from(self.trans),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }
}

/// `[v]x`, the cross-product matrix.
#[inline(always)]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Spatial motion vector (twist / acceleration), (linear; angular).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Linear part (velocity of the point at the frame origin).
    pub lin: Vector3<f64>,
    /// Angular part.
    pub ang: Vector3<f64>,
}

impl Motion {
    /// Zero motion.
    #[inline(always)]
    pub fn zero() -> Motion {
        Motion {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }
    /// `self x m` (motion cross product, Featherstone eq. 2.31).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }
    /// `self x* f` (force cross product, Featherstone eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }
    /// `self * s`.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }
    /// `self + o`.
    #[inline(always)]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
    /// Power pairing `<self, f>` = lin.f_lin + ang.f_ang.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
    /// As a 6-vector (linear; angular).
    #[inline(always)]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
    /// From a 6-vector (linear; angular).
    #[inline(always)]
    pub fn from_vector(v: &Vector6<f64>) -> Motion {
        Motion {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

/// Spatial force vector (wrench), (linear force; moment about the frame origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force {
    /// Force.
    pub lin: Vector3<f64>,
    /// Moment about the frame origin.
    pub ang: Vector3<f64>,
}

impl Force {
    /// Zero force.
    #[inline(always)]
    pub fn zero() -> Force {
        Force {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }
    /// `self + o`.
    #[inline(always)]
    pub fn add(&self, o: &Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
    /// As a 6-vector (linear; angular).
    #[inline(always)]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
    /// From a 6-vector (linear; angular).
    #[inline(always)]
    pub fn from_vector(v: &Vector6<f64>) -> Force {
        Force {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

/// Spatial inertia of a rigid body about a frame origin (Featherstone section 2.13):
/// mass m, first moment h = m c (c = centre of mass), rotational inertia `i_o` about the origin
/// (`i_o = I_c - m [c]x^2`). In this form inertias expressed in one frame simply add up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass.
    pub mass: f64,
    /// First moment of mass, m c.
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin.
    pub i_o: Matrix3<f64>,
}

impl Inertia {
    /// Zero inertia (massless body).
    pub fn zero() -> Inertia {
        Inertia {
            mass: 0.0,
            h: Vector3::zeros(),
            i_o: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass and rotational inertia about the centre of mass.
    pub fn from_com(mass: f64, com: Vector3<f64>, i_c: Matrix3<f64>) -> Inertia {
        let s = skew(&com);
        Inertia {
            mass,
            h: com * mass,
            i_o: i_c - s * s * mass,
        }
    }

    /// Centre of mass (origin if massless).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// `I v`: momentum of the body moving with twist v.
    #[inline(always)]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.mass - self.h.cross(&v.ang),
            ang: self.i_o * v.ang + self.h.cross(&v.lin),
        }
    }

    /// Inertia expressed in b -> expressed in a, for `m = a_M_b`.
    #[inline(always)]
    pub fn transformed(&self, m: &Se3) -> Inertia {
        let h_r = m.rot * self.h;
        // R I R^T, symmetric: 6 entries of (R I) R^T
        let r = &m.rot;
        let t = r * self.i_o;
        let e = |a: usize, b: usize| {
            t[(a, 0)] * r[(b, 0)] + t[(a, 1)] * r[(b, 1)] + t[(a, 2)] * r[(b, 2)]
        };
        let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
        let i_r = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let p = &m.trans;
        // -[h]x[p]x - [p]x[h]x - m [p]x^2, using [a]x[b]x = b a^T - (a.b) I
        let ph = p * h_r.transpose();
        let diag = 2.0 * h_r.dot(p) + self.mass * p.norm_squared();
        let mut i_o = i_r - ph - ph.transpose() - (p * p.transpose()) * self.mass;
        i_o[(0, 0)] += diag;
        i_o[(1, 1)] += diag;
        i_o[(2, 2)] += diag;
        Inertia {
            mass: self.mass,
            h: h_r + p * self.mass,
            i_o,
        }
    }

    /// `self + o` (both expressed in the same frame).
    #[inline(always)]
    pub fn add(&self, o: &Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }

    /// 6x6 matrix (linear; angular): `[m I  -[h]x; [h]x  i_o]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let hs = skew(&self.h);
        x.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hs));
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&hs);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.i_o);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn some_se3() -> Se3 {
        Se3::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.7, 1.1])
    }

    #[test]
    fn motion_transform_roundtrip_and_matrix_duality() {
        let m = some_se3();
        let v = Motion {
            lin: Vector3::new(1.0, 2.0, 3.0),
            ang: Vector3::new(-0.5, 0.2, 0.9),
        };
        let back = m.act_inv_motion(&m.act_motion(&v));
        assert!((back.lin - v.lin).norm() < 1e-12 && (back.ang - v.ang).norm() < 1e-12);
        // power is frame invariant
        let f = Force {
            lin: Vector3::new(0.1, -2.0, 0.3),
            ang: Vector3::new(1.0, 0.0, -1.0),
        };
        let p_b = v.dot(&f);
        let p_a = m.act_motion(&v).dot(&m.act_force(&f));
        assert!((p_a - p_b).abs() < 1e-12);
        let xf = m.force_matrix();
        assert!((xf * f.to_vector() - m.act_force(&f).to_vector()).norm() < 1e-12);
    }

    #[test]
    fn inertia_transform_matches_matrix_form() {
        let i = Inertia::from_com(
            2.0,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.03, 0.001, 0.0, 0.001, 0.02, -0.002, 0.0, -0.002, 0.01),
        );
        let m = some_se3();
        let xf = m.force_matrix();
        let expected = xf * i.to_matrix() * xf.transpose();
        assert!((i.transformed(&m).to_matrix() - expected).norm() < 1e-12);
        let v = Motion {
            lin: Vector3::new(1.0, 2.0, 3.0),
            ang: Vector3::new(-0.5, 0.2, 0.9),
        };
        assert!((i.mul_motion(&v).to_vector() - i.to_matrix() * v.to_vector()).norm() < 1e-12);
        assert!((i.transformed(&m).com() - m.act_point(&i.com())).norm() < 1e-12);
        // block congruence of a general symmetric 6x6 (articulated inertia)
        let mut ia = i.to_matrix();
        ia[(0, 4)] += 0.3;
        ia[(4, 0)] += 0.3;
        ia[(1, 1)] -= 0.2;
        ia[(2, 5)] += 0.1;
        ia[(5, 2)] += 0.1;
        let expected = xf * ia * xf.transpose();
        assert!((m.transform_inertia_matrix(&ia) - expected).norm() < 1e-12);
    }

    #[test]
    fn rpy_is_urdf_convention() {
        let m = Se3::from_xyz_rpy([0.0; 3], [0.3, 0.2, 0.1]);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.1);
        assert!((m.rot - (rz * ry * rx).matrix()).norm() < 1e-14);
    }
}

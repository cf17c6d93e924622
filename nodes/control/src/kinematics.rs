//! Kinematics interface used by the CLIK (15): pose and Jacobian of the end effector, and joint limits.
//! Implemented by [`DhArm`] (standard Denavit-Hartenberg, analytic; the LWR 4+ of DESIGN.md section 5
//! is [`DhArm::lwr4plus`]) and by [`crate::kinematics::ModelKinematics`] over `coop_model` (URDF).
//!
//! Jacobian convention: rows `(linear; angular)`, base-aligned axes at the end-effector origin
//! (Pinocchio `LOCAL_WORLD_ALIGNED`), so `xdot = J qdot` is the end-effector twist in the base frame.

use nalgebra::{
    Isometry3, Matrix4, Rotation3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
};

/// Joint position and velocity limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits<const N: usize> {
    pub lower: SVector<f64, N>,
    pub upper: SVector<f64, N>,
    /// Symmetric velocity limit (> 0).
    pub velocity: SVector<f64, N>,
}

impl<const N: usize> JointLimits<N> {
    /// Unlimited positions, the given velocity limit on every joint.
    pub fn unlimited(vmax: f64) -> Self {
        JointLimits {
            lower: SVector::repeat(-1e9),
            upper: SVector::repeat(1e9),
            velocity: SVector::repeat(vmax),
        }
    }
}

/// End-effector kinematics of an `N`-joint arm.
pub trait ArmKinematics<const N: usize> {
    /// End-effector pose in the base frame and its Jacobian (base axes, at the end effector).
    fn pose_and_jacobian(&mut self, q: &SVector<f64, N>) -> (Isometry3<f64>, SMatrix<f64, 6, N>);
    /// End-effector pose only (default: through `pose_and_jacobian`).
    fn pose(&mut self, q: &SVector<f64, N>) -> Isometry3<f64> {
        self.pose_and_jacobian(q).0
    }
    fn limits(&self) -> JointLimits<N>;
}

/// Serial arm from standard DH parameters `(a, alpha, d, theta_offset)` per joint (all revolute), with a
/// fixed tool transform after the last joint.
#[derive(Debug, Clone, PartialEq)]
pub struct DhArm<const N: usize> {
    pub a: [f64; N],
    pub alpha: [f64; N],
    pub d: [f64; N],
    pub offset: [f64; N],
    pub tool: Isometry3<f64>,
    pub limits: JointLimits<N>,
}

fn dh(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct,
        st,
        ct * ca,
        -ct * sa,
        a * st,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

impl DhArm<7> {
    /// KUKA LWR 4+ (DESIGN.md section 5): a = 0, alpha = (+pi/2, -pi/2, -pi/2, +pi/2, +pi/2, -pi/2, 0),
    /// d = (0.3105, 0, 0.4, 0, 0.39, 0, 0.078) m, limits +-170/120 deg, speeds 110..184 deg/s.
    pub fn lwr4plus(tool: Isometry3<f64>) -> Self {
        use std::f64::consts::FRAC_PI_2 as H;
        let r = |x: f64| x.to_radians();
        DhArm {
            a: [0.0; 7],
            alpha: [H, -H, -H, H, H, -H, 0.0],
            d: [0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078],
            offset: [0.0; 7],
            tool,
            limits: JointLimits {
                lower: SVector::from(
                    [-170.0, -120.0, -170.0, -120.0, -170.0, -120.0, -170.0].map(r),
                ),
                upper: SVector::from([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0].map(r)),
                velocity: SVector::from([110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0].map(r)),
            },
        }
    }
}

impl<const N: usize> DhArm<N> {
    /// Planar arm of `N` revolute joints about z with link lengths `l` (for closed-form tests).
    pub fn planar(l: [f64; N], limits: JointLimits<N>) -> Self {
        DhArm {
            a: l,
            alpha: [0.0; N],
            d: [0.0; N],
            offset: [0.0; N],
            tool: Isometry3::identity(),
            limits,
        }
    }
}

fn iso_from(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned());
    Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

impl<const N: usize> ArmKinematics<N> for DhArm<N> {
    fn pose_and_jacobian(&mut self, q: &SVector<f64, N>) -> (Isometry3<f64>, SMatrix<f64, 6, N>) {
        let mut t = Matrix4::identity();
        let mut z = [Vector3::z(); N];
        let mut p = [Vector3::zeros(); N];
        for i in 0..N {
            z[i] = Vector3::new(t[(0, 2)], t[(1, 2)], t[(2, 2)]);
            p[i] = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
            t *= dh(self.a[i], self.alpha[i], self.d[i], q[i] + self.offset[i]);
        }
        let ee = iso_from(&t) * self.tool;
        let pe = ee.translation.vector;
        let mut j = SMatrix::<f64, 6, N>::zeros();
        for i in 0..N {
            let v = z[i].cross(&(pe - p[i]));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z[i]);
        }
        (ee, j)
    }
    fn limits(&self) -> JointLimits<N> {
        self.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dh_jacobian_matches_finite_differences() {
        let mut arm = DhArm::lwr4plus(Isometry3::translation(0.0, 0.0, 0.15));
        let q = SVector::<f64, 7>::from([0.3, -0.5, 0.8, 1.2, -0.4, 0.7, 0.2]);
        let (x0, j) = arm.pose_and_jacobian(&q);
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q;
            qp[i] += h;
            let mut qm = q;
            qm[i] -= h;
            let xp = arm.pose(&qp);
            let xm = arm.pose(&qm);
            let v = (xp.translation.vector - xm.translation.vector) / (2.0 * h);
            let w = (xp.rotation * xm.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!((v - j.fixed_view::<3, 1>(0, i)).norm() < 1e-7);
            assert!((w - j.fixed_view::<3, 1>(3, i)).norm() < 1e-7);
        }
        // stretched arm: along base z, height 0.3105 + 0.4 + 0.39 + 0.078 + 0.15
        let (xs, _) = arm.pose_and_jacobian(&SVector::zeros());
        assert!(
            (xs.translation.vector - Vector3::new(0.0, 0.0, 1.3285)).norm() < 1e-12,
            "{}",
            xs.translation.vector
        );
        assert!(x0.translation.vector.norm() > 0.1);
    }
}

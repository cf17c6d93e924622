//! Kinematics interface used by the CLIK (15): pose and Jacobian of the end effector, and joint limits.
//! Implemented by [`DhArm`] (standard Denavit-Hartenberg, analytic; the LWR 4+ of ARCHITECTURE.md (Arm models)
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
    /// KUKA LWR 4+ (ARCHITECTURE.md, Arm models): a = 0, alpha = (+pi/2, -pi/2, -pi/2, +pi/2, +pi/2, -pi/2, 0),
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

    /// The URDF model (coop_model) agrees with the DH parameters of ARCHITECTURE.md up to the flange.
    #[test]
    fn model_adapter_matches_dh_arm() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
        let mut m = ModelKinematics::<7>::from_urdf_file(path, "lwr_flange").unwrap();
        let mut dh = DhArm::lwr4plus(Isometry3::identity());
        for q in [
            [0.0; 7],
            [0.3, -0.5, 0.8, 1.2, -0.4, 0.7, 0.2],
            [-1.0, 1.1, -0.3, -1.5, 2.0, -0.9, 1.4],
        ] {
            let q = SVector::<f64, 7>::from(q);
            let (pm, jm) = m.pose_and_jacobian(&q);
            let (pd, jd) = dh.pose_and_jacobian(&q);
            assert!(
                (pm.translation.vector - pd.translation.vector).norm() < 1e-9,
                "{} vs {}",
                pm.translation.vector,
                pd.translation.vector
            );
            assert!(pm.rotation.angle_to(&pd.rotation) < 1e-9);
            assert!((jm - jd).amax() < 1e-9);
        }
        assert!((m.limits().upper[1] - 120f64.to_radians()).abs() < 1e-9);
        assert!(ModelKinematics::<6>::from_urdf_file(path, "lwr_ee").is_err());
        assert!(ModelKinematics::<7>::from_urdf_file(path, "nope").is_err());
    }
}

/// [`ArmKinematics`] over a `coop_model` [`coop_model::Model`] (URDF): holds the model, its
/// preallocated [`coop_model::Data`], the end-effector frame and a preallocated 6 x nv Jacobian, and
/// copies into the fixed-size outputs. No allocation per call.
#[derive(Debug, Clone)]
pub struct ModelKinematics<const N: usize> {
    pub model: coop_model::Model,
    data: coop_model::Data,
    frame: coop_model::FrameId,
    jac: nalgebra::DMatrix<f64>,
    limits: JointLimits<N>,
}

impl<const N: usize> ModelKinematics<N> {
    /// Adapter for `model` with end-effector frame `tip_frame`; the model must have exactly `N` joints.
    pub fn new(model: coop_model::Model, tip_frame: &str) -> Result<Self, crate::ControlError> {
        if model.nv() != N {
            return Err(crate::ControlError::Kinematics {
                reason: format!(
                    "model `{}` has {} joints, the controller is built for {N}",
                    model.name(),
                    model.nv()
                ),
            });
        }
        let frame = model
            .frame_id(tip_frame)
            .ok_or_else(|| crate::ControlError::Kinematics {
                reason: format!("model `{}` has no frame `{tip_frame}`", model.name()),
            })?;
        let limits = JointLimits {
            lower: SVector::from_column_slice(model.lower_position_limits()),
            upper: SVector::from_column_slice(model.upper_position_limits()),
            velocity: SVector::from_column_slice(model.velocity_limits()),
        };
        let data = coop_model::Data::new(&model);
        let jac = nalgebra::DMatrix::zeros(6, N);
        Ok(ModelKinematics {
            model,
            data,
            frame,
            jac,
            limits,
        })
    }
    /// Load a URDF file and use `tip_frame` as the end effector.
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        tip_frame: &str,
    ) -> Result<Self, crate::ControlError> {
        let m = coop_model::Model::from_urdf_file(path).map_err(|e| {
            crate::ControlError::Kinematics {
                reason: e.to_string(),
            }
        })?;
        Self::new(m, tip_frame)
    }
    /// Pose of another frame of the model at `q` (e.g. the F/T sensor).
    pub fn frame_pose(
        &mut self,
        q: &SVector<f64, N>,
        frame: coop_model::FrameId,
    ) -> Isometry3<f64> {
        coop_model::forward_kinematics(&self.model, &mut self.data, q.as_slice());
        coop_model::frame_placement(&self.model, &self.data, frame)
    }
    pub fn frame(&self) -> coop_model::FrameId {
        self.frame
    }
}

impl<const N: usize> ArmKinematics<N> for ModelKinematics<N> {
    fn pose_and_jacobian(&mut self, q: &SVector<f64, N>) -> (Isometry3<f64>, SMatrix<f64, 6, N>) {
        coop_model::frame_jacobian(
            &self.model,
            &mut self.data,
            q.as_slice(),
            self.frame,
            &mut self.jac,
        );
        let pose = coop_model::frame_placement(&self.model, &self.data, self.frame);
        let mut j = SMatrix::<f64, 6, N>::zeros();
        j.copy_from(&self.jac);
        (pose, j)
    }
    fn pose(&mut self, q: &SVector<f64, N>) -> Isometry3<f64> {
        coop_model::forward_kinematics(&self.model, &mut self.data, q.as_slice());
        coop_model::frame_placement(&self.model, &self.data, self.frame)
    }
    fn limits(&self) -> JointLimits<N> {
        self.limits
    }
}

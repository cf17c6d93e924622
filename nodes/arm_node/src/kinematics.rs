//! `coop_control::kinematics::ArmKinematics` over a `coop_model` URDF chain (glue: coop_control has no
//! coop_model dependency). The model, its workspace and the Jacobian buffer are allocated once; a call
//! allocates nothing.

use coop_control::kinematics::{ArmKinematics, JointLimits};
use coop_model::{forward_kinematics, frame_jacobian, frame_placement, Data, FrameId, Model};
use nalgebra::{DMatrix, Isometry3, SMatrix, SVector};

/// Number of joints of the suite's arms (7-DoF anthropomorphic, section IV-A).
pub const ARM_DOF: usize = 7;

/// Pose and Jacobian of the tip frame of a URDF chain (root link = base frame).
pub struct ModelKinematics {
    model: Model,
    data: Data,
    tip: FrameId,
    jac: DMatrix<f64>,
    limits: JointLimits<ARM_DOF>,
}

/// Why a chain cannot be used as an arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("{file}: chain {root} -> {tip} has {n} moving joints, the arm node needs {ARM_DOF}")]
    WrongDof {
        file: String,
        root: String,
        tip: String,
        n: usize,
    },
    #[error("{file}: link '{link}' is not in the chain {root} -> {tip}")]
    NoLink {
        file: String,
        link: String,
        root: String,
        tip: String,
    },
    #[error("{file}: link '{link}' is not rigidly attached to '{tip}' (they hang from different bodies)")]
    NotRigid {
        file: String,
        link: String,
        tip: String,
    },
}

impl ModelKinematics {
    /// Wraps a chain model; `tip_link` must be a frame of it.
    pub fn new(
        model: Model,
        file: &str,
        root_link: &str,
        tip_link: &str,
    ) -> Result<Self, KinematicsError> {
        if model.nv() != ARM_DOF {
            return Err(KinematicsError::WrongDof {
                file: file.into(),
                root: root_link.into(),
                tip: tip_link.into(),
                n: model.nv(),
            });
        }
        let tip = model
            .frame_id(tip_link)
            .ok_or_else(|| KinematicsError::NoLink {
                file: file.into(),
                link: tip_link.into(),
                root: root_link.into(),
                tip: tip_link.into(),
            })?;
        let big = 1e9;
        let lim = |v: f64, d: f64| if v.is_finite() { v } else { d };
        let limits = JointLimits {
            lower: SVector::from_fn(|j, _| lim(model.lower_position_limits()[j], -big)),
            upper: SVector::from_fn(|j, _| lim(model.upper_position_limits()[j], big)),
            velocity: SVector::from_fn(|j, _| {
                let v = model.velocity_limits()[j];
                if v.is_finite() && v > 0.0 {
                    v
                } else {
                    big
                }
            }),
        };
        let data = Data::new(&model);
        let jac = DMatrix::zeros(6, ARM_DOF);
        Ok(ModelKinematics {
            model,
            data,
            tip,
            jac,
            limits,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Placement of `link` in the tip frame (constant: both must hang from the same body).
    pub fn link_in_tip(
        &mut self,
        file: &str,
        link: &str,
        root_link: &str,
    ) -> Result<Isometry3<f64>, KinematicsError> {
        let tip_name = self.model.frame_name(self.tip).to_string();
        let f = self
            .model
            .frame_id(link)
            .ok_or_else(|| KinematicsError::NoLink {
                file: file.into(),
                link: link.into(),
                root: root_link.into(),
                tip: tip_name.clone(),
            })?;
        if self.model.frames()[f].parent != self.model.frames()[self.tip].parent {
            return Err(KinematicsError::NotRigid {
                file: file.into(),
                link: link.into(),
                tip: tip_name,
            });
        }
        let q = [0.0; ARM_DOF];
        forward_kinematics(&self.model, &mut self.data, &q);
        let t = frame_placement(&self.model, &self.data, self.tip);
        let s = frame_placement(&self.model, &self.data, f);
        Ok(t.inverse() * s)
    }

    pub fn joint_names(&self) -> &[String] {
        self.model.joint_names()
    }
}

impl ArmKinematics<ARM_DOF> for ModelKinematics {
    fn pose_and_jacobian(
        &mut self,
        q: &SVector<f64, ARM_DOF>,
    ) -> (Isometry3<f64>, SMatrix<f64, 6, ARM_DOF>) {
        frame_jacobian(
            &self.model,
            &mut self.data,
            q.as_slice(),
            self.tip,
            &mut self.jac,
        );
        let pose = frame_placement(&self.model, &self.data, self.tip);
        let j = SMatrix::<f64, 6, ARM_DOF>::from_fn(|r, c| self.jac[(r, c)]);
        (pose, j)
    }
    fn pose(&mut self, q: &SVector<f64, ARM_DOF>) -> Isometry3<f64> {
        forward_kinematics(&self.model, &mut self.data, q.as_slice());
        frame_placement(&self.model, &self.data, self.tip)
    }
    fn limits(&self) -> JointLimits<ARM_DOF> {
        self.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn urdf() -> String {
        format!("{}/../../urdf/robot2.urdf", env!("CARGO_MANIFEST_DIR"))
    }

    #[test]
    fn jacobian_matches_finite_differences_of_the_pose() {
        let m = Model::from_urdf_chain(urdf(), "base_link", "left_lwr_ee").unwrap();
        let mut k = ModelKinematics::new(m, "robot2.urdf", "base_link", "left_lwr_ee").unwrap();
        let q = SVector::<f64, 7>::from([0.2, -0.4, 0.3, 1.1, -0.2, 0.6, 0.1]);
        let (x0, j) = k.pose_and_jacobian(&q);
        assert!((k.pose(&q).translation.vector - x0.translation.vector).norm() < 1e-15);
        let h = 1e-6;
        for i in 0..7 {
            let (mut qp, mut qm) = (q, q);
            qp[i] += h;
            qm[i] -= h;
            let (xp, xm) = (k.pose(&qp), k.pose(&qm));
            let v = (xp.translation.vector - xm.translation.vector) / (2.0 * h);
            let w = (xp.rotation * xm.rotation.inverse()).scaled_axis() / (2.0 * h);
            assert!((v - j.fixed_view::<3, 1>(0, i)).norm() < 1e-7, "joint {i}");
            assert!((w - j.fixed_view::<3, 1>(3, i)).norm() < 1e-7, "joint {i}");
        }
        // the sensor sits 0.015 m after the flange, the ee 0.15 m: 0.135 m behind the ee along its -x
        let s = k
            .link_in_tip("robot2.urdf", "left_lwr_ft_sensor", "base_link")
            .unwrap();
        assert!(
            (s.translation.vector - nalgebra::Vector3::new(-0.135, 0.0, 0.0)).norm() < 1e-12,
            "{s}"
        );
        assert!(k.limits().upper[1] > 2.0 && k.limits().velocity[0] > 1.0);
    }

    #[test]
    fn wrong_chains_are_refused_with_the_reason() {
        let m = Model::from_urdf_chain(urdf(), "left_lwr_link_2", "left_lwr_ee").unwrap();
        let e = ModelKinematics::new(m, "robot2.urdf", "left_lwr_link_2", "left_lwr_ee")
            .err()
            .unwrap();
        assert!(e.to_string().contains("needs 7"), "{e}");
        let m = Model::from_urdf_chain(urdf(), "base_link", "left_lwr_ee").unwrap();
        let mut k = ModelKinematics::new(m, "robot2.urdf", "base_link", "left_lwr_ee").unwrap();
        let e = k
            .link_in_tip("robot2.urdf", "left_lwr_link_3", "base_link")
            .unwrap_err();
        assert!(e.to_string().contains("not rigidly attached"), "{e}");
        let e = k
            .link_in_tip("robot2.urdf", "nope", "base_link")
            .unwrap_err();
        assert!(e.to_string().contains("'nope'"), "{e}");
    }
}

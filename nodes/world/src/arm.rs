//! One arm: joint state integrated with the arm's rigid-body dynamics (ABA) under the computed-torque
//! tracker (12)-(13) plus the grasp coupling `J^T f`.
//!
//! - True dynamics: `coop_model::aba` on the TRUE chain model (root = the platform's `base_link`, so the torso
//!   mount is part of the chain): `qdd = M^-1 (tau_ct + J^T w - C - g)` with `w` the coupling wrench on the
//!   end effector (platform axes) and `J` the LOCAL_WORLD_ALIGNED end-effector Jacobian in the platform frame.
//! - Moving base: the platform's linear acceleration `a_p` enters through the effective gravity
//!   `g_eff = R_p^T (g - a_p)` of the arm's model (the base frame is then treated as inertial); the fictitious
//!   forces of the platform's rotation (Coriolis, centrifugal and Euler terms, with |wz| < 0.1 rad/s in the
//!   experiment) and the platform's own inertia are neglected. Kinematically the base motion is exact: the
//!   end-effector pose and twist in the world include the platform pose and twist.
//! - Controller (12)-(13), running at the step rate `Ts` and held (zero-order hold) over the substeps like a
//!   1 kHz robot controller: `tau_ct = M^(q_r) u + C^(q_r, qd_r) + g^(q_r)` with
//!   `u = qdd_r + K_P (q_r - q_m) + K_D (qd_r - qd_m)`, evaluated as one RNEA of the ESTIMATED (controller-side)
//!   model: `tau_ct = rnea^(q_r, qd_r, u)`; saturated at the effort limits. `q_m = q + encoder offset`.
//! - Joint limits: position clamped, the velocity into the limit removed (inelastic stop).

use coop_model::{aba, frame_jacobian, frame_placement, rnea, Data, FrameId, Model};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};

use crate::config::JointGains;
use crate::grasp::{ClosingWrench, GraspGeometry};
use crate::platform::OmniPlatform;
use crate::sensor::ForceTorqueSensor;

/// Joint reference of one arm for one step: q_r, qd_r, qdd_r (15).
/// Empty `velocities` / `accelerations` mean zeros.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointReference {
    /// q_r, rad.
    pub positions: Vec<f64>,
    /// qd_r, rad/s.
    pub velocities: Vec<f64>,
    /// qdd_r, rad/s^2.
    pub accelerations: Vec<f64>,
}

impl JointReference {
    /// Reference holding `q` at rest.
    pub fn hold(q: &[f64]) -> Self {
        Self {
            positions: q.to_vec(),
            velocities: vec![0.0; q.len()],
            accelerations: vec![0.0; q.len()],
        }
    }
}

/// Simulated arm (state, models, workspace).
#[derive(Debug, Clone)]
pub struct Arm {
    pub(crate) name: String,
    pub(crate) platform: usize,
    pub(crate) model: Model,
    pub(crate) data: Data,
    pub(crate) ctrl_model: Model,
    pub(crate) ctrl_data: Data,
    pub(crate) tip: FrameId,
    pub(crate) sensor_frame: FrameId,
    pub(crate) gains: JointGains,
    pub(crate) grasp: GraspGeometry,
    pub(crate) closing: ClosingWrench,
    pub(crate) sensor: ForceTorqueSensor,
    pub(crate) encoder_offset: DVector<f64>,
    pub(crate) q: DVector<f64>,
    pub(crate) v: DVector<f64>,
    // Reference of the current step.
    pub(crate) q_r: DVector<f64>,
    pub(crate) qd_r: DVector<f64>,
    pub(crate) qdd_r: DVector<f64>,
    // Workspace.
    u: DVector<f64>,
    pub(crate) tau_ct: DVector<f64>,
    tau: DVector<f64>,
    pub(crate) jac: DMatrix<f64>,
    // Kinematics of the current state.
    pub(crate) ee_world: Isometry3<f64>,
    pub(crate) ee_twist: Vector6<f64>,
    pub(crate) sensor_world: Isometry3<f64>,
    /// Coupling wrench on the end effector, world axes, at the end-effector origin.
    pub(crate) wrench: Vector6<f64>,
    pub(crate) frame_buffer: Vec<Isometry3<f64>>,
}

/// Everything an `Arm` is built from.
pub(crate) struct ArmParts {
    pub name: String,
    pub platform: usize,
    pub model: Model,
    pub ctrl_model: Model,
    pub tip: FrameId,
    pub sensor_frame: FrameId,
    pub gains: JointGains,
    pub grasp: GraspGeometry,
    pub closing: ClosingWrench,
    pub sensor: ForceTorqueSensor,
    pub encoder_offset: DVector<f64>,
    pub q: DVector<f64>,
}

impl Arm {
    pub(crate) fn new(p: ArmParts) -> Self {
        let n = p.model.nv();
        let data = Data::new(&p.model);
        let ctrl_data = Data::new(&p.ctrl_model);
        let frames = p.model.frames().len();
        let q_r = &p.q + &p.encoder_offset;
        Self {
            name: p.name,
            platform: p.platform,
            data,
            ctrl_data,
            tip: p.tip,
            sensor_frame: p.sensor_frame,
            gains: p.gains,
            grasp: p.grasp,
            closing: p.closing,
            sensor: p.sensor,
            encoder_offset: p.encoder_offset,
            v: DVector::zeros(n),
            q_r,
            qd_r: DVector::zeros(n),
            qdd_r: DVector::zeros(n),
            u: DVector::zeros(n),
            tau_ct: DVector::zeros(n),
            tau: DVector::zeros(n),
            jac: DMatrix::zeros(6, n),
            ee_world: Isometry3::identity(),
            ee_twist: Vector6::zeros(),
            sensor_world: Isometry3::identity(),
            wrench: Vector6::zeros(),
            frame_buffer: vec![Isometry3::identity(); frames],
            q: p.q,
            model: p.model,
            ctrl_model: p.ctrl_model,
        }
    }

    /// Number of joints.
    pub fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Copies a reference in (lengths checked by the caller).
    pub(crate) fn set_reference(&mut self, r: &JointReference) {
        self.q_r.as_mut_slice().copy_from_slice(&r.positions);
        if r.velocities.is_empty() {
            self.qd_r.fill(0.0);
        } else {
            self.qd_r.as_mut_slice().copy_from_slice(&r.velocities);
        }
        if r.accelerations.is_empty() {
            self.qdd_r.fill(0.0);
        } else {
            self.qdd_r.as_mut_slice().copy_from_slice(&r.accelerations);
        }
    }

    /// Computed torque (12)-(13) on the estimated model from the measured state; held over the step.
    pub(crate) fn update_controller(&mut self) {
        let kp = self.gains.kp;
        let kd = self.gains.kd;
        for k in 0..self.q.len() {
            let q_m = self.q[k] + self.encoder_offset[k];
            self.u[k] = self.qdd_r[k] + kp * (self.q_r[k] - q_m) + kd * (self.qd_r[k] - self.v[k]);
        }
        let tau = rnea(
            &self.ctrl_model,
            &mut self.ctrl_data,
            self.q_r.as_slice(),
            self.qd_r.as_slice(),
            self.u.as_slice(),
        );
        let limits = self.model.effort_limits();
        for k in 0..self.q.len() {
            let lim = limits[k];
            self.tau_ct[k] = if lim.is_finite() && lim > 0.0 {
                tau[k].clamp(-lim, lim)
            } else {
                tau[k]
            };
        }
    }

    /// Forward kinematics of the current state: end-effector and sensor world poses, end-effector world
    /// twist (platform motion included) and the Jacobian (platform frame).
    pub(crate) fn update_kinematics(&mut self, platform: &OmniPlatform) {
        frame_jacobian(
            &self.model,
            &mut self.data,
            self.q.as_slice(),
            self.tip,
            &mut self.jac,
        );
        let base = platform.isometry();
        let ee_base = frame_placement(&self.model, &self.data, self.tip);
        self.ee_world = base * ee_base;
        self.sensor_world = base * frame_placement(&self.model, &self.data, self.sensor_frame);
        let mut jv = Vector6::zeros();
        jv.gemv(1.0, &self.jac, &self.v, 0.0);
        let v_lin = Vector3::new(jv[0], jv[1], jv[2]);
        let v_ang = Vector3::new(jv[3], jv[4], jv[5]);
        let w_p = platform.angular_velocity_world();
        let r = base.translation.vector;
        let lin = platform.linear_velocity_world()
            + w_p.cross(&(self.ee_world.translation.vector - r))
            + base.rotation * v_lin;
        let ang = w_p + base.rotation * v_ang;
        self.ee_twist = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
    }

    /// Semi-implicit Euler step of the joint state over `h` with the coupling wrench of the current state.
    pub(crate) fn integrate(&mut self, platform: &OmniPlatform, gravity: &Vector3<f64>, h: f64) {
        let rot = platform.isometry().rotation;
        let g_eff = rot.inverse_transform_vector(&(gravity - platform.linear_acceleration_world()));
        self.model.set_gravity(g_eff);
        let f = rot.inverse_transform_vector(&Vector3::new(
            self.wrench[0],
            self.wrench[1],
            self.wrench[2],
        ));
        let m = rot.inverse_transform_vector(&Vector3::new(
            self.wrench[3],
            self.wrench[4],
            self.wrench[5],
        ));
        let w_base = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        self.tau.copy_from(&self.tau_ct);
        self.tau.gemv_tr(1.0, &self.jac, &w_base, 1.0);
        let ddq = aba(
            &self.model,
            &mut self.data,
            self.q.as_slice(),
            self.v.as_slice(),
            self.tau.as_slice(),
        );
        self.v.axpy(h, ddq, 1.0);
        self.q.axpy(h, &self.v, 1.0);
        let lo = self.model.lower_position_limits();
        let hi = self.model.upper_position_limits();
        for k in 0..self.q.len() {
            if self.q[k] < lo[k] {
                self.q[k] = lo[k];
                self.v[k] = self.v[k].max(0.0);
            } else if self.q[k] > hi[k] {
                self.q[k] = hi[k];
                self.v[k] = self.v[k].min(0.0);
            }
        }
    }

    /// World poses of every frame of the chain (for /tf), into the preallocated buffer.
    pub(crate) fn update_frame_poses(&mut self, platform: &OmniPlatform) {
        coop_model::forward_kinematics(&self.model, &mut self.data, self.q.as_slice());
        let base = platform.isometry();
        for (k, pose) in self.frame_buffer.iter_mut().enumerate() {
            *pose = base * frame_placement(&self.model, &self.data, k);
        }
    }
}

//! One whole control cycle of one arm (Fig. 5), as the arm node calls it every `Ts`:
//! wrench to the end effector, gravity compensation (section III-A), impedance (28), desired velocity
//! (5), platform compensation (33), reference velocity (34), CLIK (15) -> joint reference.
//!
//! # Frames and order within a cycle `k`
//! - Measured wrench `h_s`: the load on the gripper at the sensor origin, sensor axes (see
//!   [`crate::object`] for the sign). Carried to the end-effector origin, base axes; the gripper's own
//!   weight (`tool_mass` at `tool_com` in the sensor frame) is removed; the object weight share
//!   `h_i,g` is removed: `Delta f_i = h_i - h_i,g`.
//! - The object orientation needed for `h_i,g` comes from the measured end-effector orientation and the
//!   estimated grasp: `R_bo = R_be eta_hat^-1` (distributed: no object pose needed).
//! - Desired end-effector velocity (5) is a body twist of `Sigma_i`; it is rotated to base axes with the
//!   orientation of the suspension point `x_i,d`, which the arm integrates itself from (5) and (33)
//!   (the paper's "virtual suspension point").
//! - Compensation (33): a twist of the platform frame at its origin (from the base coordinator); the arm
//!   turns it into its end effector's point velocity (lever arm included) in its base axes.
//! - Reference pose `x_r(k) = (p_d + Delta p, exp(theta) R_d)`, reference twist
//!   `xdot_r(k) = xdot_d + Delta xdot_imp + Delta xdot_b` (34); CLIK from `q_r(k)` gives `qdot_r(k)`,
//!   `q_r(k+1)`. Then the impedance state (driven by `Delta f(k)`) and `x_d` advance to `k+1`.
//!
//! Nothing here allocates (fixed-size nalgebra only; the kinematics adapter preallocates).

use crate::base::ee_compensation_at;
use crate::clik::{clik_step, ClikParams, ClikState};
use crate::errors::ControlError;
use crate::grasp::{desired_ee_velocity, integrate_space_twist, GraspGeometry};
use crate::impedance::{impedance_step, DiscreteImpedance, ImpedanceState};
use crate::kinematics::ArmKinematics;
use crate::object::gravity_compensation_wrench;
use nalgebra::{Isometry3, SVector, Translation3, Vector3, Vector6};

/// Parameters of one arm (immutable during a cycle).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmParams<const N: usize> {
    pub ts: f64,
    /// Estimated grasp `(rho_hat_i, eta_hat_i)` in the object frame.
    pub grasp: GraspGeometry,
    /// Number of arms sharing the object (`N` of (25)).
    pub n_arms: usize,
    /// Object mass `m_o` (kg).
    pub object_mass: f64,
    /// Whether to subtract the object weight share `h_i,g`.
    pub gravity_compensation: bool,
    /// Gravity vector in the arm base frame (m/s^2).
    pub gravity_base: Vector3<f64>,
    /// Pose of the arm base in the platform frame (the mount).
    pub base_in_platform: Isometry3<f64>,
    /// Mass of what hangs on the sensor before the grasp point (gripper), and its centre of mass in the
    /// sensor frame; removed from the measured wrench.
    pub tool_mass: f64,
    pub tool_com: Vector3<f64>,
    /// Discretised impedance (28), base axes.
    pub impedance: DiscreteImpedance,
    /// Inverse kinematics (15).
    pub clik: ClikParams<N>,
}

impl<const N: usize> ArmParams<N> {
    /// Section IV settings for one arm: `Ts`, the paper's impedance gains (exact discretisation), object
    /// mass 3.2 kg shared by `n_arms`, gravity `(0, 0, -9.81)` in the base frame, the base mounted at the
    /// platform origin (change `base_in_platform` / `gravity_base` for a real mount), default CLIK.
    pub fn paper(
        ts: f64,
        grasp: GraspGeometry,
        n_arms: usize,
        limits: crate::kinematics::JointLimits<N>,
    ) -> Result<Self, ControlError> {
        let p = ArmParams {
            ts,
            grasp,
            n_arms,
            object_mass: 3.2,
            gravity_compensation: true,
            gravity_base: Vector3::new(0.0, 0.0, -9.81),
            base_in_platform: Isometry3::identity(),
            tool_mass: 0.0,
            tool_com: Vector3::zeros(),
            impedance: DiscreteImpedance::new(
                crate::impedance::ImpedanceGains::paper(),
                ts,
                crate::impedance::Discretisation::ExactZoh,
            )?,
            clik: ClikParams::new(ts, limits),
        };
        p.validate()?;
        Ok(p)
    }

    /// Validate (clear reasons, no panics).
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(ControlError::param(
                "ts",
                format!("must be positive, got {}", self.ts),
            ));
        }
        if (self.impedance.ts - self.ts).abs() > 1e-12 || (self.clik.ts - self.ts).abs() > 1e-12 {
            return Err(ControlError::param(
                "ts",
                "impedance, CLIK and arm sample times differ",
            ));
        }
        if self.n_arms == 0 {
            return Err(ControlError::param("n_arms", "must be at least 1"));
        }
        if !(self.object_mass.is_finite() && self.object_mass >= 0.0) {
            return Err(ControlError::param(
                "object_mass",
                format!("must be >= 0, got {}", self.object_mass),
            ));
        }
        if !(self.tool_mass.is_finite() && self.tool_mass >= 0.0) {
            return Err(ControlError::param(
                "tool_mass",
                format!("must be >= 0, got {}", self.tool_mass),
            ));
        }
        if self
            .gravity_base
            .iter()
            .chain(self.grasp.rho.iter())
            .any(|x| !x.is_finite())
        {
            return Err(ControlError::param("gravity/grasp", "non-finite value"));
        }
        self.clik.validate()
    }
}

/// State of one arm (mutable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmState<const N: usize> {
    /// Suspension point `x_i,d` (desired end-effector pose, base frame).
    pub x_d: Isometry3<f64>,
    pub impedance: ImpedanceState,
    pub clik: ClikState<N>,
    pub cycles: u64,
}

impl<const N: usize> ArmState<N> {
    /// Start at rest at the joint configuration `q0`: `q_r = q0`, `x_d = FK(q0)`, no deflection.
    pub fn new<K: ArmKinematics<N>>(kin: &mut K, q0: SVector<f64, N>) -> Self {
        ArmState {
            x_d: kin.pose(&q0),
            impedance: ImpedanceState::default(),
            clik: ClikState::new(q0),
            cycles: 0,
        }
    }
}

/// Inputs of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmInputs<const N: usize> {
    /// Measured joint positions `q_i`.
    pub q: SVector<f64, N>,
    /// Wrist sensor wrench (load on the gripper), sensor frame, at the sensor origin.
    pub wrench_sensor: Vector6<f64>,
    /// Pose of the sensor frame in the end-effector frame.
    pub sensor_in_ee: Isometry3<f64>,
    /// Desired object body twist `xdot_obj,d^o` (object axes).
    pub object_twist: Vector6<f64>,
    /// Platform compensation `Delta xdot_b` (33): platform axes, at the platform origin.
    pub platform_compensation: Vector6<f64>,
}

/// Outputs of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmOutput<const N: usize> {
    /// Joint reference for the computed-torque controller (12)-(13).
    pub q_r: SVector<f64, N>,
    pub q_r_dot: SVector<f64, N>,
    pub q_r_ddot: SVector<f64, N>,
    /// Measured end-effector pose `x_i` (FK of `q`), base frame and platform frame.
    pub ee_pose: Isometry3<f64>,
    pub ee_pose_platform: Isometry3<f64>,
    /// Reference pose `x_i,r` and twist `xdot_i,r` (34) of this cycle, base frame.
    pub reference_pose: Isometry3<f64>,
    pub reference_twist: Vector6<f64>,
    /// Suspension point `x_i,d` of this cycle and its twist `xdot_i,d` (5), base frame.
    pub desired_pose: Isometry3<f64>,
    pub desired_twist: Vector6<f64>,
    /// Measured wrench at the end effector (base axes, gripper weight removed) and `Delta f_i`.
    pub wrench_ee: Vector6<f64>,
    pub delta_f: Vector6<f64>,
    /// The reading (sensor frame, at its origin) an unbiased sensor gives in this state with the object at
    /// rest: the gripper weight and, with the gravity compensation on, the weight share `h_i,g` (what
    /// [`crate::tare::SensorTare`] takes as the zero).
    pub expected_sensor_wrench: Vector6<f64>,
    /// Impedance deflection `(Delta p; theta)` and twist `Delta xdot_imp` of this cycle.
    pub deflection: Vector6<f64>,
    pub impedance_twist: Vector6<f64>,
    /// CLIK diagnostics.
    pub sigma_min: f64,
    pub damping: f64,
    pub saturated_joints: usize,
    /// True if a non-finite input was replaced (wrench by zero, q by q_r).
    pub input_rejected: bool,
}

#[inline]
fn split(v: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}
#[inline]
fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// The gravity compensation `h_i,g = G^dagger (m_o g; 0)` at the end effector `ee` (base frame): the arm's
/// share of the object weight, object axes -> base axes, at the end-effector origin; zero when it is off.
fn weight_share<const N: usize>(p: &ArmParams<N>, ee: &Isometry3<f64>) -> Vector6<f64> {
    if !(p.gravity_compensation && p.object_mass > 0.0) {
        return Vector6::zeros();
    }
    let r_bo = ee.rotation * p.grasp.eta.inverse();
    let g_o = r_bo.inverse() * p.gravity_base;
    let (hf, ht) = split(&gravity_compensation_wrench(
        p.n_arms,
        p.object_mass,
        &g_o,
        &p.grasp.rho,
    ));
    join(&(r_bo * hf), &(r_bo * ht))
}

/// What an unbiased sensor reads with the end effector at `ee` and the sensor at `t_bs` (base frame), the
/// object at rest: the share `h_g` and the gripper weight, back through the cycle's sensor chain (sensor
/// frame, at its origin).
fn expected_reading<const N: usize>(
    p: &ArmParams<N>,
    ee: &Isometry3<f64>,
    t_bs: &Isometry3<f64>,
    h_g: &Vector6<f64>,
) -> Vector6<f64> {
    let (hf, ht) = split(h_g);
    let r_bs = t_bs.rotation;
    let mut f_b = hf;
    let mut tau_b = ht - (t_bs.translation.vector - ee.translation.vector).cross(&hf);
    if p.tool_mass > 0.0 {
        let fw = p.gravity_base * p.tool_mass;
        f_b += fw;
        tau_b += (r_bs * p.tool_com).cross(&fw);
    }
    let r_sb = r_bs.inverse();
    join(&(r_sb * f_b), &(r_sb * tau_b))
}

/// [`ArmOutput::expected_sensor_wrench`] at the joint positions `q` without a cycle: what the sensor of a
/// resting arm should read there (what an arm holds its impedance on while its first tare averages).
pub fn expected_sensor_wrench<K: ArmKinematics<N>, const N: usize>(
    p: &ArmParams<N>,
    kin: &mut K,
    q: &SVector<f64, N>,
    sensor_in_ee: &Isometry3<f64>,
) -> Vector6<f64> {
    let ee = kin.pose(q);
    expected_reading(p, &ee, &(ee * sensor_in_ee), &weight_share(p, &ee))
}

/// One control cycle of arm `i` (see the module doc for the order and frames).
pub fn arm_step<K: ArmKinematics<N>, const N: usize>(
    p: &ArmParams<N>,
    s: &mut ArmState<N>,
    kin: &mut K,
    inp: &ArmInputs<N>,
) -> ArmOutput<N> {
    let mut rejected = false;
    let q = if inp.q.iter().all(|x| x.is_finite()) {
        inp.q
    } else {
        rejected = true;
        s.clik.q_r
    };
    let wrench_s = if inp.wrench_sensor.iter().all(|x| x.is_finite())
        && inp
            .sensor_in_ee
            .translation
            .vector
            .iter()
            .all(|x| x.is_finite())
    {
        inp.wrench_sensor
    } else {
        rejected = true;
        Vector6::zeros()
    };
    let obj_twist = if inp.object_twist.iter().all(|x| x.is_finite()) {
        inp.object_twist
    } else {
        rejected = true;
        Vector6::zeros()
    };
    let comp = if inp.platform_compensation.iter().all(|x| x.is_finite()) {
        inp.platform_compensation
    } else {
        rejected = true;
        Vector6::zeros()
    };

    // measured end-effector pose x_i
    let ee = kin.pose(&q);
    let ee_platform = p.base_in_platform * ee;

    // wrench: sensor -> end-effector origin, base axes; remove the gripper weight
    let t_bs = ee * inp.sensor_in_ee;
    let (fs, ts) = split(&wrench_s);
    let r_bs = t_bs.rotation;
    let mut f = r_bs * fs;
    let mut tau_s = r_bs * ts;
    if p.tool_mass > 0.0 {
        let fw = p.gravity_base * p.tool_mass;
        f -= fw;
        tau_s -= (r_bs * p.tool_com).cross(&fw);
    }
    let tau_e = tau_s + (t_bs.translation.vector - ee.translation.vector).cross(&f);
    let wrench_ee = join(&f, &tau_e);

    let h_g = weight_share(p, &ee);
    let delta_f = wrench_ee - h_g;
    let expected_sensor_wrench = expected_reading(p, &ee, &t_bs, &h_g);

    // impedance output at k, then advance with Delta f(k)  (28)
    let imp = s.impedance.output();
    let deflection = s.impedance.deflection();

    // desired end-effector velocity (5), body twist -> base axes with the suspension-point orientation
    let (vb, wb) = split(&desired_ee_velocity(&p.grasp, &obj_twist));
    let xdot_d = join(&(s.x_d.rotation * vb), &(s.x_d.rotation * wb));

    // platform compensation (33) at this end effector, platform axes -> base axes
    let (cl, ca) = split(&ee_compensation_at(&comp, &ee_platform.translation.vector));
    let r_pb_inv = p.base_in_platform.rotation.inverse();
    let xdot_b = join(&(r_pb_inv * cl), &(r_pb_inv * ca));

    // reference pose and velocity (34)
    let x_r = Isometry3::from_parts(
        Translation3::from(s.x_d.translation.vector + imp.offset.translation.vector),
        imp.offset.rotation * s.x_d.rotation,
    );
    let xdot_r = xdot_d + imp.twist + xdot_b;

    // CLIK (15)
    let c = clik_step(&p.clik, &mut s.clik, kin, &x_r, &xdot_r);

    // advance the impedance and the suspension point to k+1
    impedance_step(&p.impedance, &mut s.impedance, &delta_f);
    let desired_pose = s.x_d;
    integrate_space_twist(&mut s.x_d, &(xdot_d + xdot_b), p.ts);
    s.cycles += 1;

    ArmOutput {
        q_r: c.q_r,
        q_r_dot: c.q_r_dot,
        q_r_ddot: c.q_r_ddot,
        ee_pose: ee,
        ee_pose_platform: ee_platform,
        reference_pose: x_r,
        reference_twist: xdot_r,
        desired_pose,
        desired_twist: xdot_d,
        wrench_ee,
        delta_f,
        expected_sensor_wrench,
        deflection,
        impedance_twist: imp.twist,
        sigma_min: c.sigma_min,
        damping: c.damping,
        saturated_joints: c.saturated,
        input_rejected: rejected,
    }
}

//! Grasp coupling: a stiff 6-DoF spring-damper between an arm's end-effector frame and its TRUE grasp frame
//! on the object.
//!
//! The true grasp frame is `T_grasp = T_obj * (rho*, eta*)` (section II-A: `rho` the grasp point in the object
//! frame, `eta` the orientation of the end-effector frame relative to the object frame). The spring pulls the
//! end effector towards the grasp frame:
//!
//! `f  = K_t (p_g - p_e) + D_t (v_g - v_e) + R_e f_close`,
//! `mu = K_r log(R_g R_e^T) + D_r (w_g - w_e) + R_e mu_close`,
//!
//! world axes, force at the end-effector origin `p_e`; `(f; mu)` is the wrench exerted ON the end effector BY
//! the object; `v_g` is the velocity of the object's material point at `p_g`; `log` is the rotation vector.
//! `(f_close; mu_close)` is the gripper-closing squeeze (a constant wrench in the end-effector frame that is
//! present while the gripper is closed: the "initial tension" of the paper's arm 4).
//! The object receives the opposite wrench applied at the same point `p_e` (action = reaction on one line of
//! action): force `-f`, torque about its centre of mass `-mu - (p_e - p_o) x f`, so the pair exerts no net force
//! and no net torque on the closed system.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Stiffness and damping of the grasp spring-damper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSpring {
    /// Translational stiffness, N/m.
    pub stiffness_linear: f64,
    /// Rotational stiffness (on the rotation-vector error), N m/rad.
    pub stiffness_angular: f64,
    /// Translational damping, N s/m.
    pub damping_linear: f64,
    /// Rotational damping, N m s/rad.
    pub damping_angular: f64,
}

impl Default for GraspSpring {
    /// 2e4 N/m and 2e2 N m/rad; damping near critical for the effective masses at a 7-DoF wrist
    /// (about 1 kg and 0.01 kg m^2): 2 sqrt(k m) = 283 N s/m and 2.8 N m s/rad.
    fn default() -> Self {
        Self {
            stiffness_linear: 2.0e4,
            stiffness_angular: 2.0e2,
            damping_linear: 250.0,
            damping_angular: 2.5,
        }
    }
}

/// Grasp geometry `(rho, eta)`: the end-effector frame relative to the object frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspGeometry {
    /// Grasp point in the object frame, m.
    pub rho: Vector3<f64>,
    /// Orientation of the end-effector frame in the object frame.
    pub eta: UnitQuaternion<f64>,
}

impl GraspGeometry {
    /// Grasp from `rho` and `eta` given as (w, x, y, z) like the paper; the quaternion is normalised.
    pub fn new(rho: [f64; 3], eta_wxyz: [f64; 4]) -> Self {
        Self {
            rho: Vector3::from(rho),
            eta: quaternion_wxyz(eta_wxyz),
        }
    }
    /// The grasp as the fixed transform object -> end effector.
    pub fn offset(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.rho), self.eta)
    }
    /// World pose of the grasp frame for the object pose `object`.
    pub fn grasp_frame(&self, object: &Isometry3<f64>) -> Isometry3<f64> {
        object * self.offset()
    }
}

/// Unit quaternion from (w, x, y, z) components (normalised).
pub fn quaternion_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Velocity of a body's material point at `point`, for a body with reference point `origin` moving with
/// world twist `(v; w)` at `origin`.
pub fn point_velocity(
    twist: &Vector6<f64>,
    origin: &Vector3<f64>,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    let v = twist.fixed_rows::<3>(0).into_owned();
    let w = twist.fixed_rows::<3>(3).into_owned();
    v + w.cross(&(point - origin))
}

/// Closing squeeze of the gripper (wrench on the end effector in its own frame, at its origin).
pub type ClosingWrench = Vector6<f64>;

/// Wrench ON the end effector BY the object (world axes, at the end-effector origin), see module docs.
///
/// `ee_twist` is the end effector's world twist at its origin, `grasp_point_twist` the object's twist taken
/// at the grasp origin (`point_velocity` of the object at `grasp.translation`; angular part = object's).
pub fn coupling_wrench(
    spring: &GraspSpring,
    ee: &Isometry3<f64>,
    ee_twist: &Vector6<f64>,
    grasp: &Isometry3<f64>,
    grasp_point_twist: &Vector6<f64>,
    closing: &ClosingWrench,
) -> Vector6<f64> {
    let dp = grasp.translation.vector - ee.translation.vector;
    let dr = (grasp.rotation * ee.rotation.inverse()).scaled_axis();
    let dv = grasp_point_twist.fixed_rows::<3>(0) - ee_twist.fixed_rows::<3>(0);
    let dw = grasp_point_twist.fixed_rows::<3>(3) - ee_twist.fixed_rows::<3>(3);
    let f = spring.stiffness_linear * dp
        + spring.damping_linear * dv
        + ee.rotation * closing.fixed_rows::<3>(0).into_owned();
    let mu = spring.stiffness_angular * dr
        + spring.damping_angular * dw
        + ee.rotation * closing.fixed_rows::<3>(3).into_owned();
    Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
}

/// Reaction on the object of the wrench `on_ee` (applied at `ee_point`): force and torque about the object's
/// centre of mass `com`, world axes.
pub fn object_reaction(
    on_ee: &Vector6<f64>,
    ee_point: &Vector3<f64>,
    com: &Vector3<f64>,
) -> Vector6<f64> {
    let f = on_ee.fixed_rows::<3>(0).into_owned();
    let mu = on_ee.fixed_rows::<3>(3).into_owned();
    let t = -mu - (ee_point - com).cross(&f);
    Vector6::new(-f.x, -f.y, -f.z, t.x, t.y, t.z)
}

/// Elastic energy stored in the spring for the pose error between `ee` and `grasp`.
pub fn spring_energy(spring: &GraspSpring, ee: &Isometry3<f64>, grasp: &Isometry3<f64>) -> f64 {
    let dp = grasp.translation.vector - ee.translation.vector;
    let dr = (grasp.rotation * ee.rotation.inverse()).scaled_axis();
    0.5 * spring.stiffness_linear * dp.norm_squared()
        + 0.5 * spring.stiffness_angular * dr.norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(t: [f64; 3], r: [f64; 3]) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(Vector3::from(t)),
            UnitQuaternion::from_scaled_axis(Vector3::from(r)),
        )
    }

    #[test]
    fn paper_grasp_frames_face_the_object_centre() {
        // eta1 = (0,0,0,1): 180 deg about z, the end-effector x axis points to -x (towards the centre).
        let g1 = GraspGeometry::new([0.39, -0.24, 0.0], [0.0, 0.0, 0.0, 1.0]);
        let obj = Isometry3::translation(0.0, 0.0, 0.9);
        let f = g1.grasp_frame(&obj);
        assert!((f.translation.vector - Vector3::new(0.39, -0.24, 0.9)).norm() < 1e-15);
        assert!((f.rotation * Vector3::x() + Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn spring_pulls_towards_the_grasp_and_is_the_energy_gradient() {
        let s = GraspSpring::default();
        let ee = pose([0.1, 0.2, 0.3], [0.1, -0.2, 0.05]);
        let g = pose([0.101, 0.199, 0.3005], [0.11, -0.19, 0.04]);
        let z = Vector6::zeros();
        let w = coupling_wrench(&s, &ee, &z, &g, &z, &z);
        // Force = -dE/dp_e by central differences.
        let eps = 1e-7;
        for k in 0..3 {
            let mut a = ee;
            a.translation.vector[k] += eps;
            let mut b = ee;
            b.translation.vector[k] -= eps;
            let grad = (spring_energy(&s, &a, &g) - spring_energy(&s, &b, &g)) / (2.0 * eps);
            assert!((w[k] + grad).abs() < 1e-5 * (1.0 + grad.abs()), "force {k}");
        }
        // The torque drives the end effector towards the grasp orientation: applying a small world rotation
        // along the torque reduces the energy.
        let tau = w.fixed_rows::<3>(3).into_owned();
        let mut rotated = ee;
        rotated.rotation = UnitQuaternion::from_scaled_axis(tau * 1e-6) * ee.rotation;
        assert!(spring_energy(&s, &rotated, &g) < spring_energy(&s, &ee, &g));
    }

    #[test]
    fn action_equals_reaction_about_any_point() {
        let s = GraspSpring::default();
        let ee = pose([0.5, -0.2, 0.9], [0.0, 0.0, 3.0]);
        let g = pose([0.503, -0.198, 0.897], [0.01, 0.02, 3.03]);
        let tw_e = Vector6::new(0.1, 0.0, -0.1, 0.2, 0.1, 0.0);
        let tw_g = Vector6::new(0.0, 0.1, 0.0, 0.0, -0.1, 0.3);
        let close = Vector6::new(0.0, 3.0, 0.0, 0.0, 0.0, 0.1);
        let w = coupling_wrench(&s, &ee, &tw_e, &g, &tw_g, &close);
        let com = Vector3::new(0.0, 0.1, 0.8);
        let r = object_reaction(&w, &ee.translation.vector, &com);
        // Net force zero, net torque about the world origin zero.
        let f_e = w.fixed_rows::<3>(0).into_owned();
        let f_o = r.fixed_rows::<3>(0).into_owned();
        assert!((f_e + f_o).norm() < 1e-12);
        let t_total = w.fixed_rows::<3>(3)
            + ee.translation.vector.cross(&f_e)
            + r.fixed_rows::<3>(3)
            + com.cross(&f_o);
        assert!(t_total.norm() < 1e-10, "{t_total}");
    }

    #[test]
    fn damping_opposes_relative_velocity_and_closing_wrench_is_in_ee_frame() {
        let s = GraspSpring::default();
        let ee = pose([0.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let z = Vector6::zeros();
        let tw_e = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let w = coupling_wrench(&s, &ee, &tw_e, &ee, &z, &z);
        assert!((w[0] + s.damping_linear).abs() < 1e-12);
        assert!((w[5] + s.damping_angular).abs() < 1e-12);
        // A squeeze along ee y, with ee rotated 90 deg about z, acts along world -x.
        let close = Vector6::new(0.0, 3.0, 0.0, 0.0, 0.0, 0.0);
        let w = coupling_wrench(&s, &ee, &z, &ee, &z, &close);
        assert!((w.fixed_rows::<3>(0) - Vector3::new(-3.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn point_velocity_adds_rotation() {
        let tw = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 2.0);
        let v = point_velocity(&tw, &Vector3::zeros(), &Vector3::new(0.0, 1.0, 0.0));
        assert!((v - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
    }
}

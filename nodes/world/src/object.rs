//! Rigid object dynamics, eqs. (2)-(3), integrated on SE(3).
//!
//! The object frame is aligned with the principal axes of the object and has its origin at the centre of mass
//! (paper section II-A), so the inertia `J_o` is diagonal in it. State: position `p` and orientation `R` of the
//! object frame in the world, linear velocity `p_dot` (world), angular momentum `L = R J_o omega^o` (world).
//! Keeping the world angular momentum as state makes torque-free motion conserve it exactly.
//!
//! One integration step of length `h` (symplectic Euler in the coupling wrench):
//! - translation: `p_dot += (f/m + g) h`, `p += p_dot h` (symplectic Euler like the arms, so that a resting
//!   object has exactly zero velocity; free fall has the first-order error `g t h / 2`);
//! - rotation: `L += tau h`, then the free rigid-body flow over `h` by the symmetric splitting of the kinetic
//!   energy `L1^2/2J1 + L2^2/2J2 + L3^2/2J3` into three exactly solvable rotations about the body axes
//!   (McLachlan 1993; Touma and Wisdom 1994): each sub-flow rotates the body about one principal axis at the
//!   constant rate `L_k / J_k`, leaves `L` (world) unchanged and its own energy term unchanged. The composition
//!   `1(h/2) 2(h/2) 3(h) 2(h/2) 1(h/2)` is second order, symplectic and time-reversible: angular momentum is
//!   conserved to round-off, energy has a bounded O(h^2) error and no drift. The quaternion is renormalised.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::errors::WorldError;

/// Rigid object with principal inertia, eqs. (2)-(3).
#[derive(Debug, Clone)]
pub struct RigidObject {
    mass: f64,
    /// Principal moments of inertia `J_o = diag(j)` in the object frame, kg m^2.
    inertia: Vector3<f64>,
    position: Vector3<f64>,
    orientation: UnitQuaternion<f64>,
    linear_velocity: Vector3<f64>,
    angular_momentum: Vector3<f64>,
}

/// Principal moments of inertia of a thin rectangular frame of four uniform bars (length `l` along x, width `w`
/// along y, total mass `m` spread uniformly over the perimeter), about its centre.
pub fn rectangular_frame_inertia(mass: f64, length: f64, width: f64) -> Vector3<f64> {
    let per_metre = mass / (2.0 * (length + width));
    let (m_long, m_short) = (per_metre * length, per_metre * width);
    let (hl, hw) = (length / 2.0, width / 2.0);
    // Bars along x at y = +-w/2, bars along y at x = +-l/2.
    let ixx = 2.0 * m_long * hw * hw + 2.0 * m_short * width * width / 12.0;
    let iyy = 2.0 * m_long * length * length / 12.0 + 2.0 * m_short * hl * hl;
    Vector3::new(ixx, iyy, ixx + iyy)
}

impl RigidObject {
    /// Object of mass `m` and principal inertia `j` at `pose` with world linear and angular velocity.
    pub fn new(
        mass: f64,
        inertia: Vector3<f64>,
        pose: Isometry3<f64>,
        linear_velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> Result<Self, WorldError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(WorldError::Config(format!(
                "object.mass must be positive and finite, got {mass}"
            )));
        }
        if inertia.iter().any(|j| !(j.is_finite() && *j > 0.0)) {
            return Err(WorldError::Config(format!(
                "object.inertia must hold three positive principal moments, got {:?}",
                inertia.as_slice()
            )));
        }
        let (a, b, c) = (inertia.x, inertia.y, inertia.z);
        if a + b < c || b + c < a || a + c < b {
            return Err(WorldError::Config(format!(
                "object.inertia {:?} violates the triangle inequality of principal moments",
                inertia.as_slice()
            )));
        }
        let orientation = pose.rotation;
        let omega_body = orientation.inverse_transform_vector(&angular_velocity);
        let angular_momentum = orientation * inertia.component_mul(&omega_body);
        Ok(Self {
            mass,
            inertia,
            position: pose.translation.vector,
            orientation,
            linear_velocity,
            angular_momentum,
        })
    }

    /// Mass `m_o`.
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Principal inertia `J_o` (diagonal in the object frame).
    pub fn inertia(&self) -> Vector3<f64> {
        self.inertia
    }
    /// Pose of the object frame in the world.
    pub fn pose(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.position), self.orientation)
    }
    /// Position of the centre of mass (world).
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }
    /// Orientation of the object frame.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }
    /// Linear velocity of the centre of mass, world frame.
    pub fn linear_velocity(&self) -> Vector3<f64> {
        self.linear_velocity
    }
    /// Angular velocity `omega^o` in the object (body) frame.
    pub fn angular_velocity_body(&self) -> Vector3<f64> {
        self.orientation
            .inverse_transform_vector(&self.angular_momentum)
            .component_div(&self.inertia)
    }
    /// Angular velocity, world frame.
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.orientation * self.angular_velocity_body()
    }
    /// Twist (1) in the world frame: (p_dot; omega).
    pub fn twist(&self) -> Vector6<f64> {
        let w = self.angular_velocity();
        let v = self.linear_velocity;
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }
    /// Twist (1) expressed in the object frame: (R^T p_dot; omega^o).
    pub fn twist_body(&self) -> Vector6<f64> {
        let v = self
            .orientation
            .inverse_transform_vector(&self.linear_velocity);
        let w = self.angular_velocity_body();
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }
    /// Angular momentum about the centre of mass, world frame.
    pub fn angular_momentum(&self) -> Vector3<f64> {
        self.angular_momentum
    }
    /// Linear momentum, world frame.
    pub fn linear_momentum(&self) -> Vector3<f64> {
        self.mass * self.linear_velocity
    }
    /// Kinetic energy (translation + rotation).
    pub fn kinetic_energy(&self) -> f64 {
        let w = self.angular_velocity_body();
        0.5 * self.mass * self.linear_velocity.norm_squared()
            + 0.5 * w.dot(&self.inertia.component_mul(&w))
    }
    /// Potential energy in the uniform gravity field `g` (zero at the world origin).
    pub fn potential_energy(&self, gravity: &Vector3<f64>) -> f64 {
        -self.mass * gravity.dot(&self.position)
    }

    /// Eqs. (2)-(3): body-frame acceleration `x_ddot^o = M_o^-1 (f^o - C_o^o)` for the applied wrench
    /// `f^o` (force; torque about the centre of mass, object frame) in the gravity field `g` (world).
    pub fn body_acceleration(
        &self,
        wrench_body: &Vector6<f64>,
        gravity: &Vector3<f64>,
    ) -> Vector6<f64> {
        let g_o = self.orientation.inverse_transform_vector(gravity);
        let w = self.angular_velocity_body();
        let f = wrench_body.fixed_rows::<3>(0) + self.mass * g_o;
        let t = wrench_body.fixed_rows::<3>(3) - w.cross(&self.inertia.component_mul(&w));
        let a = f / self.mass;
        let alpha = t.component_div(&self.inertia);
        Vector6::new(a.x, a.y, a.z, alpha.x, alpha.y, alpha.z)
    }

    /// Advances the object by `h` under the wrench `wrench` (force; torque about the centre of mass, both in
    /// world axes) and gravity `g`, see the module documentation. Allocation free.
    pub fn step(&mut self, wrench: &Vector6<f64>, gravity: &Vector3<f64>, h: f64) {
        let a_coupling = wrench.fixed_rows::<3>(0) / self.mass;
        self.linear_velocity += (a_coupling + gravity) * h;
        self.position += self.linear_velocity * h;
        self.angular_momentum += wrench.fixed_rows::<3>(3) * h;
        self.free_rotation(h);
    }

    /// Exact flow of the k-th kinetic energy term over `h`: rotation about body axis k at rate L_k / J_k.
    fn axis_flow(&mut self, k: usize, h: f64) {
        let l_body = self
            .orientation
            .inverse_transform_vector(&self.angular_momentum);
        let half = 0.5 * l_body[k] / self.inertia[k] * h;
        let (s, c) = half.sin_cos();
        let mut v = Vector3::zeros();
        v[k] = s;
        let dq = UnitQuaternion::new_unchecked(Quaternion::from_parts(c, v));
        self.orientation *= dq;
    }

    /// Torque-free rotation over `h` (symmetric splitting, second order).
    fn free_rotation(&mut self, h: f64) {
        self.axis_flow(0, 0.5 * h);
        self.axis_flow(1, 0.5 * h);
        self.axis_flow(2, h);
        self.axis_flow(1, 0.5 * h);
        self.axis_flow(0, 0.5 * h);
        self.orientation.renormalize();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spinning() -> RigidObject {
        RigidObject::new(
            3.2,
            rectangular_frame_inertia(3.2, 1.2, 0.8),
            Isometry3::identity(),
            Vector3::zeros(),
            // Non-principal axis: the intermediate axis (y) is excited too, so the motion tumbles.
            Vector3::new(0.3, 2.0, 0.5),
        )
        .unwrap()
    }

    #[test]
    fn frame_inertia_matches_hand_computation() {
        // 3.2 kg over 4 m of bar: long bars 0.96 kg, short bars 0.64 kg.
        let j = rectangular_frame_inertia(3.2, 1.2, 0.8);
        let ixx = 2.0 * 0.96 * 0.16 + 2.0 * 0.64 * 0.64 / 12.0;
        let iyy = 2.0 * 0.96 * 1.44 / 12.0 + 2.0 * 0.64 * 0.36;
        assert!((j.x - ixx).abs() < 1e-12 && (j.y - iyy).abs() < 1e-12);
        assert!((j.z - ixx - iyy).abs() < 1e-12);
    }

    #[test]
    fn torque_free_tumbling_conserves_energy_and_angular_momentum() {
        let mut o = spinning();
        let e0 = o.kinetic_energy();
        let l0 = o.angular_momentum();
        let w0 = o.angular_velocity_body();
        let g = Vector3::zeros();
        let h = 1e-4;
        let mut max_dw: f64 = 0.0;
        let mut max_de: f64 = 0.0;
        for _ in 0..100_000 {
            o.step(&Vector6::zeros(), &g, h);
            max_de = max_de.max((o.kinetic_energy() - e0).abs() / e0);
            max_dw = max_dw.max((o.angular_velocity_body() - w0).norm());
        }
        // The body rates really change (tumbling about the unstable intermediate axis) ...
        assert!(max_dw > 1.0, "motion did not tumble: {max_dw}");
        // ... while momentum is conserved to round-off and energy to the O(h^2) splitting error.
        assert!((o.angular_momentum() - l0).norm() < 1e-12 * l0.norm().max(1.0) * 1e3);
        assert!(max_de < 1e-7, "relative energy error {max_de}");
        assert!((o.orientation().norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn free_fall_is_g_t_squared_over_two() {
        let mut o = RigidObject::new(
            3.2,
            Vector3::new(0.4, 0.7, 1.1),
            Isometry3::translation(0.0, 0.0, 0.9),
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
        let g = Vector3::new(0.0, 0.0, -9.81);
        for _ in 0..10_000 {
            o.step(&Vector6::zeros(), &g, 1e-4);
        }
        let t = 1.0;
        // Symplectic Euler: z_n = z_0 - g h^2 n (n + 1) / 2 = z_0 - g t^2 / 2 - g t h / 2 exactly.
        let h = 1e-4;
        assert!((o.position().z - (0.9 - 9.81 * t * t / 2.0 - 9.81 * t * h / 2.0)).abs() < 1e-9);
        assert!((o.position().z - (0.9 - 9.81 * t * t / 2.0)).abs() < 2e-4 * 9.81 * t * t / 2.0);
        assert!((o.linear_velocity().z + 9.81 * t).abs() < 1e-9);
        assert!(o.position().xy().norm() < 1e-15);
    }

    #[test]
    fn integration_follows_equation_two_under_constant_wrench() {
        // Small step from rest: the realised acceleration equals (2)-(3) evaluated by body_acceleration.
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
        let mut o = RigidObject::new(
            2.0,
            Vector3::new(0.2, 0.3, 0.4),
            Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.3), rot),
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
        let g = Vector3::new(0.0, 0.0, -9.81);
        let wb = Vector6::new(1.0, -2.0, 3.0, 0.05, 0.02, -0.04);
        let acc = o.body_acceleration(&wb, &g);
        let f_world = rot * wb.fixed_rows::<3>(0).into_owned();
        let t_world = rot * wb.fixed_rows::<3>(3).into_owned();
        let w = Vector6::new(
            f_world.x, f_world.y, f_world.z, t_world.x, t_world.y, t_world.z,
        );
        let h = 1e-6;
        o.step(&w, &g, h);
        let lin = o
            .orientation()
            .inverse_transform_vector(&o.linear_velocity())
            / h;
        let ang = o.angular_velocity_body() / h;
        for k in 0..3 {
            assert!((lin[k] - acc[k]).abs() < 1e-6, "linear {k}");
            assert!((ang[k] - acc[3 + k]).abs() < 1e-4, "angular {k}");
        }
    }

    #[test]
    fn gyroscopic_term_of_equation_three() {
        // omega x J omega with omega = (1, 1, 0), J = diag(1, 2, 3): (0, 0, 1*2 - 1*1) = (0, 0, 1).
        let o = RigidObject::new(
            1.0,
            Vector3::new(1.0, 2.0, 3.0),
            Isometry3::identity(),
            Vector3::zeros(),
            Vector3::new(1.0, 1.0, 0.0),
        )
        .unwrap();
        let a = o.body_acceleration(&Vector6::zeros(), &Vector3::zeros());
        assert!((a[5] + 1.0 / 3.0).abs() < 1e-15);
        assert!(a[3].abs() < 1e-15 && a[4].abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_inertia() {
        let e = RigidObject::new(
            1.0,
            Vector3::new(1.0, 1.0, 5.0),
            Isometry3::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("triangle"));
    }
}

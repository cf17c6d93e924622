//! Small SO(3) helpers shared by the modules: cross-product matrix `S(.)`, rotation vectors
//! (`exp`/`log`), the left Jacobian of SO(3) and the quaternion propagation matrix `Q` of eq. (9).

use nalgebra::{Matrix3, Matrix4x3, Rotation3, UnitQuaternion, Vector3};

/// Skew-symmetric cross-product matrix `S(a)` with `S(a) b = a x b` (used in (4) and (25)).
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion: the SO(3) logarithm.
#[inline]
pub fn log_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.scaled_axis()
}

/// Rotation vector of a rotation matrix.
#[inline]
pub fn log_rot(r: &Rotation3<f64>) -> Vector3<f64> {
    r.scaled_axis()
}

/// SO(3) exponential of a rotation vector.
#[inline]
pub fn exp_quat(theta: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*theta)
}

/// Left Jacobian of SO(3): `d/dt exp(theta) = S(J_l(theta) theta_dot) exp(theta)`, i.e. the
/// (space-frame) angular velocity of `exp(theta(t))` is `J_l(theta) theta_dot`.
pub fn left_jacobian(theta: &Vector3<f64>) -> Matrix3<f64> {
    let a = theta.norm();
    let s = skew(theta);
    if a < 1e-6 {
        // series: I + S/2 + S^2/6
        return Matrix3::identity() + s * 0.5 + s * s / 6.0;
    }
    let a2 = a * a;
    Matrix3::identity() + s * ((1.0 - a.cos()) / a2) + s * s * ((a - a.sin()) / (a2 * a))
}

/// Quaternion propagation matrix `Q` of eq. (9): for the quaternion `q = (w, x, y, z)` of a frame
/// whose angular velocity `omega` is expressed in the **body** frame, `q_dot = Q(q) omega` with
/// `q_dot = 1/2 q (x) (0, omega)`. Rows ordered (w, x, y, z) as the paper writes quaternions.
pub fn quaternion_propagation_matrix(q: &UnitQuaternion<f64>) -> Matrix4x3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    0.5 * Matrix4x3::new(-x, -y, -z, w, -z, y, z, w, -x, -y, x, w)
}

/// One step of the quaternion propagation (9) over `dt` with constant body angular velocity: the
/// exact solution `q exp(omega dt)` (the integral of `Q(q) omega`), renormalised.
#[inline]
pub fn propagate_body(
    q: &UnitQuaternion<f64>,
    omega_body: &Vector3<f64>,
    dt: f64,
) -> UnitQuaternion<f64> {
    q * exp_quat(&(omega_body * dt))
}

/// Same with the angular velocity expressed in the space (base) frame: `exp(omega dt) q`.
#[inline]
pub fn propagate_space(
    q: &UnitQuaternion<f64>,
    omega_space: &Vector3<f64>,
    dt: f64,
) -> UnitQuaternion<f64> {
    exp_quat(&(omega_space * dt)) * q
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Quaternion;

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn q_matrix_matches_quaternion_product() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.5, 1.2);
        let w = Vector3::new(0.2, -0.9, 0.4);
        let qd = quaternion_propagation_matrix(&q) * w;
        let prod = q.quaternion() * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;
        assert!((qd - nalgebra::Vector4::new(prod.w, prod.i, prod.j, prod.k)).norm() < 1e-14);
    }

    #[test]
    fn left_jacobian_is_derivative_of_exp() {
        let th = Vector3::new(0.4, -0.8, 0.3);
        let thd = Vector3::new(-0.2, 0.5, 0.9);
        let h = 1e-6;
        let r1 = exp_quat(&(th + thd * h));
        let r0 = exp_quat(&(th - thd * h));
        let omega = log_quat(&(r1 * r0.inverse())) / (2.0 * h);
        assert!((omega - left_jacobian(&th) * thd).norm() < 1e-8);
        let small = Vector3::new(1e-8, 0.0, 0.0);
        assert!((left_jacobian(&small) - Matrix3::identity()).norm() < 1e-7);
    }
}

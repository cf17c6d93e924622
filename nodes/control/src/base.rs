//! Mobile-platform coordination, eqs. (31)-(34): the base potential, its gradient descent (32), the
//! end-effector compensation (33) and the reference-velocity composition (34).
//!
//! # Conventions
//! Everything is expressed in the current platform frame (x forward, z up), so the platform pose in
//! its own frame is `x_k,b = 0` (text after (31)); the gradient is still taken with respect to
//! `x_k,b = (p_k,x, p_k,y, phi_k,z)` and evaluated there.
//! `p_c = (x_i + x_j)/2`, `Delta p = (x_i - x_j)/2` (x-y components) with `i` the **left** arm (+y)
//! and `j` the right arm. Angle: the paper's `arctan(Delta p_x / Delta p_y)` is replaced by
//! `psi = atan2(-Delta p_x, Delta p_y)`, the heading of the normal to the line joining the end
//! effectors (zero when the left end effector is straight left of the right one). It equals
//! `-arctan(Delta p_x / Delta p_y)` for `Delta p_y > 0`: with the paper's sign the platform would turn
//! away from the end effectors; `psi` turns it with them and is defined in all four quadrants.

use nalgebra::{Vector2, Vector3, Vector6};

/// Coefficients `c_x, c_y, c_phi` and desired offsets `d_x, d_y, d_phi` of (31), plus optional
/// saturations of the commanded platform velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasePotential {
    pub c_x: f64,
    pub c_y: f64,
    pub c_phi: f64,
    pub d_x: f64,
    pub d_y: f64,
    pub d_phi: f64,
    /// Maximum platform linear speed (m/s); `f64::INFINITY` for none.
    pub max_linear: f64,
    /// Maximum platform angular speed (rad/s).
    pub max_angular: f64,
}

impl BasePotential {
    /// Section IV-B offsets `d_x = 0.80 m, d_y = 0, d_phi = 0` with gains `c = 0.5` (the paper does not
    /// print them; `2c = 1/s` gives a 1 s platform time constant).
    pub fn paper() -> Self {
        BasePotential {
            c_x: 0.5,
            c_y: 0.5,
            c_phi: 0.5,
            d_x: 0.80,
            d_y: 0.0,
            d_phi: 0.0,
            max_linear: 0.5,
            max_angular: 0.5,
        }
    }
}

/// `p_c = (x_i + x_j)/2` and `Delta p = (x_i - x_j)/2` (x-y components, platform frame).
#[inline]
pub fn ee_centre_and_half_distance(
    p_left: &Vector3<f64>,
    p_right: &Vector3<f64>,
) -> (Vector2<f64>, Vector2<f64>) {
    let c = (p_left + p_right) * 0.5;
    let d = (p_left - p_right) * 0.5;
    (Vector2::new(c.x, c.y), Vector2::new(d.x, d.y))
}

/// Heading of the end-effector pair `psi = atan2(-Delta p_x, Delta p_y)` (replaces `arctan(Delta p_x/Delta p_y)`).
#[inline]
pub fn ee_pair_heading(delta_p: &Vector2<f64>) -> f64 {
    (-delta_p.x).atan2(delta_p.y)
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = (a + std::f64::consts::PI) % t;
    if x < 0.0 {
        x += t;
    }
    x - std::f64::consts::PI
}

/// Base potential (31) at platform pose `x_k,b = (p_x, p_y, phi)` (platform frame; 0 for the current one).
pub fn base_potential(
    v: &BasePotential,
    x_kb: &Vector3<f64>,
    p_left: &Vector3<f64>,
    p_right: &Vector3<f64>,
) -> f64 {
    let (c, d) = ee_centre_and_half_distance(p_left, p_right);
    let ex = (c.x - x_kb.x) - v.d_x;
    let ey = (c.y - x_kb.y) - v.d_y;
    let ephi = wrap(ee_pair_heading(&d) - x_kb.z - v.d_phi);
    v.c_x * ex * ex + v.c_y * ey * ey + v.c_phi * ephi * ephi
}

/// Analytic gradient `nabla V_base(x_k,b)` of (31) with respect to `(p_k,x, p_k,y, phi_k,z)`.
pub fn base_potential_gradient(
    v: &BasePotential,
    x_kb: &Vector3<f64>,
    p_left: &Vector3<f64>,
    p_right: &Vector3<f64>,
) -> Vector3<f64> {
    let (c, d) = ee_centre_and_half_distance(p_left, p_right);
    let ex = (c.x - x_kb.x) - v.d_x;
    let ey = (c.y - x_kb.y) - v.d_y;
    let ephi = wrap(ee_pair_heading(&d) - x_kb.z - v.d_phi);
    Vector3::new(-2.0 * v.c_x * ex, -2.0 * v.c_y * ey, -2.0 * v.c_phi * ephi)
}

/// Gradient descent (32): platform velocity `xdot_k,b = -nabla V_base(0)` (platform frame:
/// `(v_x, v_y, omega_z)`), saturated to `max_linear`, `max_angular` (direction kept).
pub fn platform_velocity(
    v: &BasePotential,
    p_left: &Vector3<f64>,
    p_right: &Vector3<f64>,
) -> Vector3<f64> {
    let mut u = -base_potential_gradient(v, &Vector3::zeros(), p_left, p_right);
    let lin = (u.x * u.x + u.y * u.y).sqrt();
    if lin > v.max_linear {
        let f = v.max_linear / lin;
        u.x *= f;
        u.y *= f;
    }
    u.z = u.z.clamp(-v.max_angular, v.max_angular);
    u
}

/// End-effector compensation (33), the paper's form: `Delta xdot_i,b = +nabla V_base = -xdot_k,b`, as
/// a 6D twist of the platform frame (platform axes, at the platform origin): `(-v_x, -v_y, 0; 0, 0, -omega_z)`.
pub fn ee_compensation(platform_velocity: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        -platform_velocity.x,
        -platform_velocity.y,
        0.0,
        0.0,
        0.0,
        -platform_velocity.z,
    )
}

/// Velocity that the compensation twist (33) induces at an end effector at `p_ee` (platform frame):
/// a world-fixed point seen from a platform moving with `(v, omega)` moves with `-v - omega x p`, so the
/// end effector must move with `c_lin + c_ang x p_ee` (`c = ee_compensation(...)`) to stay put. With
/// `omega = 0` this is exactly (33); the rotational part adds the lever arm the paper leaves out.
pub fn ee_compensation_at(compensation: &Vector6<f64>, p_ee: &Vector3<f64>) -> Vector6<f64> {
    let cl = Vector3::new(compensation[0], compensation[1], compensation[2]);
    let ca = Vector3::new(compensation[3], compensation[4], compensation[5]);
    let v = cl + ca.cross(p_ee);
    Vector6::new(v.x, v.y, v.z, ca.x, ca.y, ca.z)
}

/// Reference velocity (34): `xdot_i,r = xdot_i,d + Delta xdot_i,imp + Delta xdot_i,b`.
#[inline]
pub fn reference_velocity(
    xdot_d: &Vector6<f64>,
    xdot_imp: &Vector6<f64>,
    xdot_b: &Vector6<f64>,
) -> Vector6<f64> {
    xdot_d + xdot_imp + xdot_b
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry2, Point2, Rotation2};
    use proptest::prelude::*;

    #[test]
    fn minimum_at_desired_offset() {
        let v = BasePotential::paper();
        let l = Vector3::new(0.8, 0.25, 0.9);
        let r = Vector3::new(0.8, -0.25, 0.9);
        assert!(base_potential(&v, &Vector3::zeros(), &l, &r) < 1e-20);
        assert!(platform_velocity(&v, &l, &r).norm() < 1e-12);
        // EE centre 0.1 m too far ahead -> platform drives forward
        let u = platform_velocity(&v, &(l + Vector3::x() * 0.1), &(r + Vector3::x() * 0.1));
        assert!((u - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
        // pair turned CCW by 0.2 rad about the centre -> platform turns CCW
        let rot = Rotation2::new(0.2);
        let c = Vector2::new(0.8, 0.0);
        let lt = c + rot * Vector2::new(0.0, 0.25);
        let rt = c + rot * Vector2::new(0.0, -0.25);
        let u = platform_velocity(
            &v,
            &Vector3::new(lt.x, lt.y, 0.9),
            &Vector3::new(rt.x, rt.y, 0.9),
        );
        assert!((u.z - 0.2).abs() < 1e-12, "{u}");
        let comp = ee_compensation(&u);
        assert!((comp[5] + 0.2).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn gradient_matches_finite_difference(x in proptest::array::uniform3(-0.3..0.3f64),
                                              l in proptest::array::uniform3(-1.0..1.0f64),
                                              r in proptest::array::uniform3(-1.0..1.0f64)) {
            let v = BasePotential { c_x: 0.7, c_y: 1.3, c_phi: 0.4, d_x: 0.8, d_y: 0.1, d_phi: 0.05, max_linear: 1.0, max_angular: 1.0 };
            let mut pl = Vector3::from(l); pl.y += 1.5; // keep the pair heading away from +-pi
            let pr = Vector3::from(r);
            let x = Vector3::from(x);
            let g = base_potential_gradient(&v, &x, &pl, &pr);
            let h = 1e-6;
            for k in 0..3 {
                let mut xp = x; xp[k] += h;
                let mut xm = x; xm[k] -= h;
                let num = (base_potential(&v, &xp, &pl, &pr) - base_potential(&v, &xm, &pl, &pr)) / (2.0 * h);
                prop_assert!((num - g[k]).abs() < 1e-6, "k {} num {} an {}", k, num, g[k]);
            }
        }
    }

    /// Gradient descent moves the platform (world simulation) to d_x behind the EE centre, facing them.
    #[test]
    fn descent_converges_to_d_x_behind_ee_centre() {
        let v = BasePotential::paper();
        let l_w = Point2::new(2.0, 1.3);
        let r_w = Point2::new(2.1, 0.8); // pair heading: normal to r->l
        let mut pose = Isometry2::new(Vector2::new(0.3, 0.2), 0.4);
        let dt = 0.001;
        for _ in 0..30000 {
            let inv = pose.inverse();
            let l = inv * l_w;
            let r = inv * r_w;
            let u = platform_velocity(
                &v,
                &Vector3::new(l.x, l.y, 0.9),
                &Vector3::new(r.x, r.y, 0.9),
            );
            let vw = pose.rotation * Vector2::new(u.x, u.y);
            pose = Isometry2::new(
                pose.translation.vector + vw * dt,
                pose.rotation.angle() + u.z * dt,
            );
        }
        let c = (l_w.coords + r_w.coords) * 0.5;
        let d = (l_w.coords - r_w.coords) * 0.5;
        let heading = (-d.x).atan2(d.y);
        assert!(
            (pose.rotation.angle() - heading).abs() < 1e-6,
            "{} {}",
            pose.rotation.angle(),
            heading
        );
        let expect = c - Rotation2::new(heading) * Vector2::new(0.8, 0.0);
        assert!(
            (pose.translation.vector - expect).norm() < 1e-6,
            "{} vs {}",
            pose.translation.vector,
            expect
        );
    }

    #[test]
    fn compensation_keeps_world_point_fixed() {
        // platform twist u; an EE moving with ee_compensation_at stays fixed in the world
        let u = Vector3::new(0.1, -0.05, 0.3);
        let p = Vector3::new(0.8, 0.25, 0.9);
        let c = ee_compensation_at(&ee_compensation(&u), &p);
        // world velocity of EE = platform point velocity + platform-frame velocity
        let v_platform_point = Vector3::new(u.x, u.y, 0.0) + Vector3::new(0.0, 0.0, u.z).cross(&p);
        let v_rel = Vector3::new(c[0], c[1], c[2]);
        assert!((v_platform_point + v_rel).norm() < 1e-15);
        assert!((c[5] + u.z).abs() < 1e-15);
        let xr = reference_velocity(
            &Vector6::repeat(1.0),
            &Vector6::repeat(2.0),
            &Vector6::repeat(3.0),
        );
        assert_eq!(xr, Vector6::repeat(6.0));
    }
}

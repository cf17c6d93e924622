//! Internal and external wrenches for a team size known at run time: eqs. (23)-(26) with the
//! no-squeeze pseudo-inverse (25), and the map of a wrist-sensor reading into the object frame.
//! (coop_control's versions are const-generic over the arm count; the tests check these against
//! them.)

use nalgebra::{Isometry3, Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

fn split(w: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        w.fixed_rows::<3>(0).into_owned(),
        w.fixed_rows::<3>(3).into_owned(),
    )
}

fn join(f: Vector3<f64>, t: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// Net object wrench (23): `f_obj^o = G f^o = sum_i (f_i; tau_i + rho_i x f_i)`.
pub fn object_wrench(rho: &[Vector3<f64>], f: &[Vector6<f64>]) -> Vector6<f64> {
    rho.iter().zip(f).fold(Vector6::zeros(), |acc, (r, w)| {
        let (fi, ti) = split(w);
        acc + join(fi, ti + r.cross(&fi))
    })
}

/// External part (26): `f_ext^o = G^dagger G f^o`; arm `i` gets `(1/N)(F; T - rho_i x F)` of the
/// net wrench `(F; T)` (25).
pub fn external_wrench(rho: &[Vector3<f64>], f: &[Vector6<f64>], out: &mut [Vector6<f64>]) {
    let (ff, tt) = split(&object_wrench(rho, f));
    let n = rho.len() as f64;
    for (o, r) in out.iter_mut().zip(rho) {
        *o = join(ff / n, (tt - r.cross(&ff)) / n);
    }
}

/// Internal part (24): `f_int^o = (I - G^dagger G) f^o`.
pub fn internal_wrench(rho: &[Vector3<f64>], f: &[Vector6<f64>], out: &mut [Vector6<f64>]) {
    external_wrench(rho, f, out);
    for (o, fi) in out.iter_mut().zip(f) {
        *o = fi - *o;
    }
}

/// Map of a wrist-sensor reading (sensor frame, at the sensor origin) to the wrench at the grasp
/// point in object axes, the `f_i^o` of (23):
///
/// `f^o = R_os f_s`, `tau^o = R_os tau_s + (R_oe p_es) x f^o`,
///
/// with `R_oe = R(eta_i)` the (estimated) end-effector orientation in the object frame, and
/// `T_es = (R_es, p_es)` the sensor frame in the end-effector frame (URDF, parameters or /tf);
/// `R_os = R_oe R_es`. The reference point moves from the sensor origin to the end-effector
/// (grasp) point, which is where `G_i` (4) expects the wrench. The sign is the sensor's: the
/// wrench the object exerts on the end effector.
pub fn sensor_to_object_map(
    eta: &UnitQuaternion<f64>,
    sensor_in_ee: &Isometry3<f64>,
) -> Matrix6<f64> {
    let r_os = (eta * sensor_in_ee.rotation)
        .to_rotation_matrix()
        .into_inner();
    let p = eta * sensor_in_ee.translation.vector;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r_os);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&r_os);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&p) * r_os));
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_control::object::GraspMatrix;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn check<const N: usize>(seed: &mut u64) {
        let rho: [Vector3<f64>; N] =
            core::array::from_fn(|_| Vector3::new(rnd(seed), rnd(seed), rnd(seed)));
        let f: [Vector6<f64>; N] =
            core::array::from_fn(|_| Vector6::from_fn(|_, _| 30.0 * rnd(seed)));
        let g = GraspMatrix::new(rho);
        let want_int = coop_control::internal::internal_wrench(&g, &f);
        let want_ext = coop_control::internal::external_wrench(&g, &f);
        let mut int = vec![Vector6::zeros(); N];
        let mut ext = vec![Vector6::zeros(); N];
        internal_wrench(&rho, &f, &mut int);
        external_wrench(&rho, &f, &mut ext);
        for i in 0..N {
            assert!((int[i] - want_int[i]).norm() < 1e-12, "N={N} arm {i}");
            assert!((ext[i] - want_ext[i]).norm() < 1e-12);
        }
        assert!((object_wrench(&rho, &f) - g.object_wrench(&f)).norm() < 1e-12);
        // the internal part exerts no net wrench (null space of G), and (24)+(26) = f
        assert!(object_wrench(&rho, &int).norm() < 1e-10);
    }

    #[test]
    fn dynamic_matches_coop_control_for_several_team_sizes() {
        let mut s = 7u64;
        for _ in 0..50 {
            check::<1>(&mut s);
            check::<2>(&mut s);
            check::<3>(&mut s);
            check::<4>(&mut s);
            check::<7>(&mut s);
            check::<16>(&mut s);
        }
    }

    #[test]
    fn matches_dense_projector() {
        // (I - G^dagger G) with the printed (25), dense
        let rho = [
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ];
        let g = GraspMatrix::new(rho);
        let p =
            nalgebra::DMatrix::<f64>::identity(24, 24) - g.pseudo_inverse_dense() * g.to_dense();
        let mut s = 3u64;
        let f: Vec<Vector6<f64>> = (0..4)
            .map(|_| Vector6::from_fn(|_, _| 10.0 * rnd(&mut s)))
            .collect();
        let stacked =
            nalgebra::DVector::from_iterator(24, f.iter().flat_map(|v| v.iter().copied()));
        let want = p * stacked;
        let mut int = vec![Vector6::zeros(); 4];
        internal_wrench(&rho, &f, &mut int);
        for i in 0..4 {
            for k in 0..6 {
                assert!((int[i][k] - want[6 * i + k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn sensor_map_moves_the_reference_point_and_rotates() {
        // sensor 0.135 m behind the ee along its x axis, ee turned 180 deg about z in the object
        let t_es = Isometry3::from_parts(
            nalgebra::Translation3::new(-0.135, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0),
        );
        let eta = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI);
        let m = sensor_to_object_map(&eta, &t_es);
        // independent route: a force at the ee point, expressed in the sensor frame at its origin
        let f_o = Vector3::new(1.0, -2.0, 3.0);
        let tau_o = Vector3::new(0.1, 0.2, -0.3);
        let t_os = Isometry3::from_parts(nalgebra::Translation3::identity(), eta) * t_es;
        let s_o = t_os.translation.vector; // sensor origin, object axes, from the ee point
        let f_s = t_os.rotation.inverse() * f_o;
        let tau_s = t_os.rotation.inverse() * (tau_o + (Vector3::zeros() - s_o).cross(&f_o));
        let got = m * join(f_s, tau_s);
        assert!((got - join(f_o, tau_o)).norm() < 1e-12, "{got}");
    }
}

//! The computation of the node, without ROS: wrist wrenches -> object frame -> internal/external parts
//! (24)-(26) with the no-squeeze inverse (25) of `coop_control`.
//!
//! # How a sensor wrench gets into the object frame
//! The wrist sensor reports `h_s`: the wrench ON the end effector BY the object, in the `ft_sensor` frame at its
//! origin (the project's convention, `coop_world::sensor`). Between the sensor and the end-effector (grasp) frame
//! there are only fixed joints, so `T_es` (sensor pose in the end-effector frame) is a constant of the URDF
//! (computed once by forward kinematics). The grasp is rigid, so the end-effector frame IS the grasp frame on the
//! object, whose orientation in the object frame is the arm's ESTIMATED grasp `eta_i` (`R_oe`, the same estimate
//! the arm controller uses, paper section IV). Hence, with `r = p_s^e`:
//!
//! `f_e = R_es f_s`, `mu_e = R_es mu_s + r x f_e` (reduced to the end-effector origin = grasp point),
//! `f_i^o = (R_oe f_e; R_oe mu_e)` (object axes, at the grasp point `rho_i`).
//!
//! No joint angles and no object pose are needed: like the arm controllers, the analysis relies on the
//! estimated grasp only, which is what makes a biased `eta_4` visible as internal stress (section IV-B).
//! Sign: `f_i^o` keeps the sensor's convention (load on the gripper); `G f^o` is then minus the net wrench the
//! grippers apply to the object, and (24) is linear, so the internal part simply flips sign with the convention.

use coop_control::team::{internal_of, object_wrench, sensor_to_object};
use coop_control::ControlError;
use nalgebra::{Isometry3, UnitQuaternion, Vector3, Vector6};

/// Per-arm constants of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmGeometry {
    /// Estimated grasp point in the object frame.
    pub rho: Vector3<f64>,
    /// Estimated grasp orientation `R_oe`.
    pub eta: UnitQuaternion<f64>,
    /// Pose of the sensor frame in the end-effector frame (URDF constant).
    pub sensor_in_ee: Isometry3<f64>,
}

impl ArmGeometry {
    /// Sensor wrench (sensor frame, at its origin) -> object axes, at the grasp point
    /// ([`coop_control::team::sensor_to_object`]).
    pub fn to_object(&self, h_s: &Vector6<f64>) -> Vector6<f64> {
        sensor_to_object(&self.eta, &self.sensor_in_ee, h_s)
    }
}

/// Result for one arm: measured (object frame), internal (24), external (26).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmWrenches {
    pub measured: Vector6<f64>,
    pub internal: Vector6<f64>,
    pub external: Vector6<f64>,
}

/// (24)/(26) for a team of `rho.len()` arms; `f` in the object frame at the grasp points: the
/// internal part `f_i - (1/N) G_i^-1 G f` of `coop_control::team` ((23), [`internal_of`])
/// (the sim bridge's internal-force monitor uses the same maths), external = measured - internal.
/// Allocation free, any team size; a wrong size is an error.
pub fn split(
    rho: &[Vector3<f64>],
    f: &[Vector6<f64>],
    out: &mut [ArmWrenches],
) -> Result<(), ControlError> {
    let n = f.len();
    if out.len() != n || rho.len() != n || n == 0 {
        return Err(ControlError::TeamSize {
            grasps: rho.len(),
            wrenches: n,
            outputs: out.len(),
        });
    }
    let w = object_wrench(rho, f);
    for ((o, fi), r) in out.iter_mut().zip(f).zip(rho) {
        let internal = internal_of(n, r, fi, &w);
        *o = ArmWrenches {
            measured: *fi,
            internal,
            external: fi - internal,
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Translation3};

    fn paper_rho() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ]
    }

    /// Independent reference: dense G, the printed G^dagger of (25), (I - G^dagger G) f.
    fn dense_internal(rho: &[Vector3<f64>], f: &[Vector6<f64>]) -> DVector<f64> {
        let n = rho.len();
        let mut g = DMatrix::<f64>::zeros(6, 6 * n);
        let mut gd_t = DMatrix::<f64>::zeros(6, 6 * n);
        for (i, r) in rho.iter().enumerate() {
            let s = nalgebra::Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
            let mut gi = DMatrix::<f64>::identity(6, 6);
            gi.view_mut((3, 0), (3, 3)).copy_from(&s);
            g.view_mut((0, 6 * i), (6, 6)).copy_from(&gi);
            let mut top = DMatrix::<f64>::identity(6, 6);
            top.view_mut((0, 3), (3, 3)).copy_from(&s);
            gd_t.view_mut((0, 6 * i), (6, 6)).copy_from(&top);
        }
        let gd = gd_t.transpose() / n as f64;
        let mut fv = DVector::<f64>::zeros(6 * n);
        for (i, fi) in f.iter().enumerate() {
            fv.rows_mut(6 * i, 6).copy_from(fi);
        }
        (DMatrix::<f64>::identity(6 * n, 6 * n) - &gd * &g) * fv
    }

    #[test]
    fn split_matches_dense_reference_for_every_team_size() {
        let all = paper_rho();
        for n in 1..=4 {
            let rho = &all[..n];
            let f: Vec<Vector6<f64>> = (0..n)
                .map(|i| Vector6::from_fn(|r, _| ((i * 6 + r) as f64 * 0.37).sin() * 10.0))
                .collect();
            let mut out = vec![ArmWrenches::default(); n];
            split(rho, &f, &mut out).unwrap();
            let want = dense_internal(rho, &f);
            for i in 0..n {
                assert!(
                    (out[i].internal - want.rows(6 * i, 6)).norm() < 1e-12,
                    "n={n} arm {i}"
                );
                assert!((out[i].internal + out[i].external - f[i]).norm() < 1e-12);
            }
        }
        let mut out = vec![ArmWrenches::default(); 9];
        assert!(split(&[Vector3::zeros(); 8], &[Vector6::zeros(); 9], &mut out).is_err());
        assert!(split(&[], &[], &mut []).is_err());
        // any team size: 16 arms
        let rho16: Vec<Vector3<f64>> = (0..16)
            .map(|i| Vector3::new((i as f64).cos(), (i as f64).sin(), 0.0))
            .collect();
        let f16: Vec<Vector6<f64>> = (0..16)
            .map(|i| Vector6::from_fn(|r, _| ((i * 6 + r) as f64 * 0.37).sin() * 10.0))
            .collect();
        let mut out16 = vec![ArmWrenches::default(); 16];
        split(&rho16, &f16, &mut out16).unwrap();
        let want = dense_internal(&rho16, &f16);
        for (i, o) in out16.iter().enumerate() {
            assert!((o.internal - want.rows(6 * i, 6)).norm() < 1e-12);
        }
    }

    #[test]
    fn sensor_wrench_reaches_the_object_frame() {
        // Sensor 0.05 m behind the ee along ee z, sensor axes = ee axes; grasp turned 180 deg about z.
        let g = ArmGeometry {
            rho: Vector3::new(0.39, -0.24, 0.0),
            eta: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
            sensor_in_ee: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, -0.05),
                UnitQuaternion::identity(),
            ),
        };
        // Pure force along sensor x: at the ee origin, torque r x f = (0,0,-0.05) x (2,0,0) = (0,-0.1,0).
        let w = g.to_object(&Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0));
        let want = Vector6::new(-2.0, 0.0, 0.0, 0.0, 0.1, 0.0);
        assert!((w - want).norm() < 1e-12, "{w}");
    }

    #[test]
    fn squeeze_between_opposite_arms_is_internal_and_balanced_load_is_not() {
        let rho = paper_rho();
        let d = (rho[3] - rho[0]).normalize() * 5.0;
        let mut f = vec![Vector6::zeros(); 4];
        f[0] = Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0);
        f[3] = -f[0];
        let mut out = vec![ArmWrenches::default(); 4];
        split(&rho, &f, &mut out).unwrap();
        assert!((out[0].internal - f[0]).norm() < 1e-12);
        assert!(out[1].internal.norm() < 1e-12);
        // The weight shared equally (no-squeeze distribution) has no internal part.
        let share: Vec<Vector6<f64>> = rho
            .iter()
            .map(|r| {
                let fz = Vector3::new(0.0, 0.0, -7.85);
                let t = -r.cross(&fz);
                Vector6::new(fz.x, fz.y, fz.z, t.x, t.y, t.z)
            })
            .collect();
        split(&rho, &share, &mut out).unwrap();
        assert!(out.iter().all(|o| o.internal.norm() < 1e-12));
    }
}

//! The arm node's ROS 2 parameters (docs/lockstep_protocol.md, "The arm node's parameters"), their
//! validation and the live-tunable set.
//!
//! Structural parameters (mode, ts, arm_id, platform, urdf, links) are read-only. Everything else
//! (grasp estimate, object mass, gravity compensation, impedance (28), CLIK gains, stale timeout, tool)
//! can be set live: the node-level validator refuses a proposed state with the reason (e.g. a stiffness
//! that makes the discretised impedance unstable at `ts`, via `coop_control::impedance::impedance_stability`),
//! and the accepted state is prepared off the control thread ([`Tunables`]) and handed to the loop.

use coop_control::errors::ControlError;
use coop_control::grasp::GraspGeometry;
use coop_control::impedance::{DiscreteImpedance, Discretisation, ImpedanceGains};
use coop_control::object_impedance::{arm_impedances_from_object, ObjectImpedance};
use coop_control::tuning::rotate_matrix;
use coop_lockstep::Mode;
use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;
use nalgebra::{Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};

pub use crate::parameters_generated::Params;

/// Declares every parameter of the arm node (its schema `nodes/arm_node/parameters.yaml`), and the
/// validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b)
        .validator(|v: &ParamView<'_>| Params::from_view(v).and_then(|p| validate(&p)).map(|_| ()))
}

/// The live-tunable part of the arm's parameters, validated and prepared (impedance discretised):
/// moved into the control loop without allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunables {
    pub grasp: GraspGeometry,
    pub n_arms: usize,
    pub object_mass: f64,
    pub gravity_compensation: bool,
    pub impedance: DiscreteImpedance,
    pub ik_gain: f64,
    pub ik_damping_max: f64,
    pub ik_sigma_threshold: f64,
    pub ik_nullspace_gain: f64,
    pub stale_timeout: f64,
    pub tool_mass: f64,
    pub tool_com: Vector3<f64>,
}

/// A fixed-size list of finite values.
fn arr<const L: usize>(n: &str, v: &[f64]) -> Result<[f64; L], String> {
    if v.len() != L {
        return Err(format!("parameter '{n}' needs {L} values, got {}", v.len()));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("parameter '{n}'[{i}] is not finite"));
    }
    let mut a = [0.0; L];
    a.copy_from_slice(v);
    Ok(a)
}

fn num(n: &str, x: f64) -> Result<f64, String> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("parameter '{n}' is not finite"))
    }
}

/// Validates a (proposed) parameter state and prepares the tunables.
pub fn validate(s: &Params) -> Result<Tunables, String> {
    Mode::parse(&s.mode)?;
    let ts = num("ts", s.ts)?;
    let rho = arr::<3>("grasp.rho", &s.grasp.rho)?;
    let eta = arr::<4>("grasp.eta", &s.grasp.eta)?;
    let qn = Quaternion::new(eta[0], eta[1], eta[2], eta[3]);
    if (qn.norm() - 1.0).abs() > 1e-2 {
        return Err(format!(
            "parameter 'grasp.eta' (w, x, y, z) = {eta:?} is not a unit quaternion (norm {:.4})",
            qn.norm()
        ));
    }
    let n_arms = s.n_arms;
    if n_arms < 1 {
        return Err(format!("parameter 'n_arms' must be >= 1, got {n_arms}"));
    }
    let gains = if s.object_impedance.enabled {
        arm_impedance_from_object(s, n_arms as usize)?
    } else {
        let m = arr::<6>("impedance.mass", &s.impedance.mass)?;
        let d = arr::<6>("impedance.damping", &s.impedance.damping)?;
        let k = arr::<6>("impedance.stiffness", &s.impedance.stiffness)?;
        ImpedanceGains {
            m: Matrix6::from_diagonal(&Vector6::from(m)),
            d: Matrix6::from_diagonal(&Vector6::from(d)),
            k: Matrix6::from_diagonal(&Vector6::from(k)),
        }
    };
    // signs, definiteness and the stability of the exact ZOH discretisation at ts are checked by
    // coop_control (a singular K, i.e. a zero stiffness, is only marginally stable and refused)
    let (m, d, k) = (gains.m.diagonal(), gains.d.diagonal(), gains.k.diagonal());
    let impedance = DiscreteImpedance::new(gains, ts, Discretisation::ExactZoh).map_err(|e| {
        format!(
            "impedance (M {:?}, D {:?}, K {:?}) refused at ts = {ts} s: {e}",
            m.as_slice(),
            d.as_slice(),
            k.as_slice()
        )
    })?;
    let ik_gain = num("ik.gain", s.ik.gain)?;
    if ik_gain * ts >= 2.0 {
        return Err(format!("parameter 'ik.gain' = {ik_gain} makes the discrete CLIK loop unstable at ts = {ts} s (need ik.gain * ts < 2)"));
    }
    Ok(Tunables {
        grasp: GraspGeometry::new(Vector3::from(rho), UnitQuaternion::from_quaternion(qn)),
        n_arms: n_arms as usize,
        object_mass: num("object.mass", s.object.mass)?,
        gravity_compensation: s.gravity_compensation,
        impedance,
        ik_gain,
        ik_damping_max: num("ik.damping_max", s.ik.damping_max)?,
        ik_sigma_threshold: num("ik.sigma_threshold", s.ik.sigma_threshold)?,
        ik_nullspace_gain: num("ik.nullspace_gain", s.ik.nullspace_gain)?,
        stale_timeout: num("stale_timeout", s.stale_timeout)?,
        tool_mass: num("tool.mass", s.tool.mass)?,
        tool_com: Vector3::from(arr::<3>("tool.com", &s.tool.com)?),
    })
}

/// This arm's impedance (28) from the desired object impedance (issue 9, item 4): the per-arm block of
/// `coop_control::object_impedance::arm_impedances_from_object` for the team's grasp points `team.rho`
/// and shares (`load_share`, equal without it), in object axes, turned into this arm's root axes with
/// `object_impedance.object_orientation` (`X_b = R_bo X_o R_bo^T`). A refusal names the parameter and the
/// library's reason (e.g. a rotational stiffness below the grasp-spread bound).
fn arm_impedance_from_object(s: &Params, n: usize) -> Result<ImpedanceGains, String> {
    let index = (s.arm_id - 1).max(0) as usize;
    if index >= n {
        return Err(format!(
            "parameter 'arm_id' = {} is outside the team of n_arms = {n}",
            index + 1
        ));
    }
    let rho = &s.team.rho;
    if rho.len() != 3 * n || rho.iter().any(|x| !x.is_finite()) {
        return Err(format!("parameter 'team.rho': object_impedance needs the team's grasp points, 3 x n_arms = {} finite values, got {}", 3 * n, rho.len()));
    }
    let grasps: Vec<GraspGeometry> = (0..n)
        .map(|j| {
            GraspGeometry::new(
                Vector3::new(rho[3 * j], rho[3 * j + 1], rho[3 * j + 2]),
                UnitQuaternion::identity(),
            )
        })
        .collect();
    let mut shares = s.load_share.clone();
    if shares.is_empty() {
        shares = vec![1.0; n];
    } else if shares.len() != n {
        return Err(format!(
            "parameter 'load_share' needs one share per arm (n_arms = {n}), got {}",
            shares.len()
        ));
    }
    let o = arr::<4>(
        "object_impedance.object_orientation",
        &s.object_impedance.object_orientation,
    )?;
    let q = Quaternion::new(o[0], o[1], o[2], o[3]);
    if (q.norm() - 1.0).abs() > 1e-2 {
        return Err(format!("parameter 'object_impedance.object_orientation' (w, x, y, z) = {o:?} is not a unit quaternion (norm {:.4})", q.norm()));
    }
    let r_bo = UnitQuaternion::from_quaternion(q)
        .to_rotation_matrix()
        .into_inner();
    let tol = s.object_impedance.coupling_tolerance;
    let m = arr::<6>("object_impedance.mass", &s.object_impedance.mass)?;
    let d = arr::<6>("object_impedance.damping", &s.object_impedance.damping)?;
    let k = arr::<6>("object_impedance.stiffness", &s.object_impedance.stiffness)?;
    let diag3 =
        |x: &[f64; 6], a: usize| Matrix3::from_diagonal(&Vector3::new(x[a], x[a + 1], x[a + 2]));
    let desired = ObjectImpedance {
        m_t: diag3(&m, 0),
        m_r: diag3(&m, 3),
        d_t: diag3(&d, 0),
        d_r: diag3(&d, 3),
        k_t: diag3(&k, 0),
        k_r: diag3(&k, 3),
    };
    let block = arm_impedances_from_object(&grasps, &desired, &shares, tol)
        .map(|s| s.arms_object_axes[index])
        .map_err(|e| {
            let param = match &e {
                ControlError::BelowGraspSpread { quantity, .. } => match quantity.as_str() {
                    "M" => "object_impedance.mass",
                    "D" => "object_impedance.damping",
                    _ => "object_impedance.stiffness",
                },
                _ => "object_impedance",
            };
            format!("parameter '{param}' refused for arm {}: {e}", index + 1)
        })?;
    Ok(ImpedanceGains {
        m: rotate_matrix(&block.m, &r_bo),
        d: rotate_matrix(&block.d, &r_bo),
        k: rotate_matrix(&block.k, &r_bo),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Section IV-B impedance: `M = diag(6 I3, 0.5 I3)`, `D = diag(200 I3, 10 I3)`, `K = diag(200 I3, 10 I3)`.
    const PAPER_MASS: [f64; 6] = [6.0, 6.0, 6.0, 0.5, 0.5, 0.5];
    const PAPER_DAMPING: [f64; 6] = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0];
    const PAPER_STIFFNESS: [f64; 6] = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0];
    /// The object impedance (27) the paper's arms compose on the paper's grasp (equal shares):
    /// `M_o = diag(24 I3; 2 + 6 s)`, `D_o = diag(800 I3; 40 + 200 s)`, `K_o` as `D_o`, with the grasp
    /// spread `s = (sum y_i^2, sum x_i^2, sum x_i^2 + y_i^2) = (0.272, 0.6084, 0.8804) m^2`.
    const PAPER_OBJECT_MASS: [f64; 6] = [24.0, 24.0, 24.0, 3.632, 5.6504, 7.2824];
    const PAPER_OBJECT_DAMPING: [f64; 6] = [800.0, 800.0, 800.0, 94.4, 161.68, 216.08];
    const PAPER_OBJECT_STIFFNESS: [f64; 6] = PAPER_OBJECT_DAMPING;

    /// The schema's defaults are the paper's impedance, and its object impedance composes back to it
    /// (below).
    #[test]
    fn schema_defaults_are_the_papers_gains() {
        let p = Params::default();
        assert_eq!(p.impedance.mass, PAPER_MASS);
        assert_eq!(p.impedance.damping, PAPER_DAMPING);
        assert_eq!(p.impedance.stiffness, PAPER_STIFFNESS);
        assert_eq!(p.object_impedance.mass, PAPER_OBJECT_MASS);
        assert_eq!(p.object_impedance.damping, PAPER_OBJECT_DAMPING);
        assert_eq!(p.object_impedance.stiffness, PAPER_OBJECT_STIFFNESS);
    }

    /// The defaults with arm 4's biased grasp estimate of the paper.
    fn paper() -> Params {
        let mut p = Params::default();
        p.grasp.rho = vec![-0.39, 0.28, 0.0];
        p.grasp.eta = vec![0.999, 0.0, 0.0, 0.0436];
        p
    }

    #[test]
    fn paper_parameters_validate_and_bad_ones_name_the_reason() {
        let t = validate(&paper()).unwrap();
        assert!(t.impedance.spectral_radius < 1.0);
        // the biased eta4 (w x y z) is a 5 degree rotation about z
        assert!((t.grasp.eta.angle().to_degrees() - 5.0).abs() < 0.01);
        type Change = fn(&mut Params);
        let cases: [(&str, Change, &str); 6] = [
            ("mode", |p| p.mode = "fast".into(), "mode must be"),
            (
                "grasp.eta",
                |p| p.grasp.eta = vec![1.0, 1.0, 0.0, 0.0],
                "not a unit quaternion",
            ),
            (
                "impedance.stiffness",
                |p| p.impedance.stiffness = vec![200.0; 5],
                "needs 6 values",
            ),
            (
                "impedance.damping",
                |p| p.impedance.damping = vec![0.0; 6],
                "no damping",
            ),
            (
                "impedance.mass",
                |p| p.impedance.mass = vec![6.0, 6.0, f64::NAN, 0.5, 0.5, 0.5],
                "'impedance.mass'[2] is not finite",
            ),
            ("ik.gain", |p| p.ik.gain = 2500.0, "ik.gain * ts < 2"),
        ];
        for (name, change, why) in cases {
            let mut m = paper();
            change(&mut m);
            let e = validate(&m).unwrap_err();
            assert!(e.contains(why), "{name}: '{e}' lacks '{why}'");
        }
    }

    fn with_object_impedance(arm_id: i64, k: [f64; 6]) -> Params {
        let mut m = paper();
        m.object_impedance.enabled = true;
        m.arm_id = arm_id;
        m.team.rho = vec![
            0.39, -0.24, 0.0, 0.39, 0.24, 0.0, -0.39, -0.28, 0.0, -0.39, 0.28, 0.0,
        ];
        m.object_impedance.stiffness = k.to_vec();
        // impedance.* are ignored with the object impedance on
        m.impedance.stiffness = vec![1.0; 6];
        m
    }
    #[test]
    fn the_papers_object_impedance_gives_every_arm_the_papers_impedance() {
        for arm in 1..=4 {
            let t = validate(&with_object_impedance(arm, PAPER_OBJECT_STIFFNESS)).unwrap();
            let g = t.impedance.gains;
            let want = |x: [f64; 6]| Matrix6::from_diagonal(&Vector6::from(x));
            assert!(
                (g.k - want(PAPER_STIFFNESS)).amax() < 1e-9,
                "arm {arm}: K {}",
                g.k
            );
            assert!(
                (g.d - want(PAPER_DAMPING)).amax() < 1e-9,
                "arm {arm}: D {}",
                g.d
            );
            assert!(
                (g.m - want(PAPER_MASS)).amax() < 1e-9,
                "arm {arm}: M {}",
                g.m
            );
        }
    }

    #[test]
    fn a_requested_object_stiffness_composes_back_from_the_four_arms() {
        use coop_control::object_impedance::compose_object_impedance;
        let k_o = [1600.0, 1600.0, 1600.0, 300.0, 400.0, 500.0];
        let rho = [
            [0.39, -0.24, 0.0],
            [0.39, 0.24, 0.0],
            [-0.39, -0.28, 0.0],
            [-0.39, 0.28, 0.0],
        ];
        let grasps: [GraspGeometry; 4] =
            core::array::from_fn(|j| GraspGeometry::from_paper(rho[j], [1.0, 0.0, 0.0, 0.0]));
        let arms: [ImpedanceGains; 4] = core::array::from_fn(|j| {
            validate(&with_object_impedance(j as i64 + 1, k_o))
                .unwrap()
                .impedance
                .gains
        });
        // per arm: 400 N/m, rotational (K_o,rr - 400 s) / 4 = (47.8, 39.16, 36.96) N m/rad
        assert!((arms[0].k[(0, 0)] - 400.0).abs() < 1e-9);
        assert!((arms[2].k[(5, 5)] - (500.0 - 400.0 * 0.8804) / 4.0).abs() < 1e-9);
        let o = compose_object_impedance(&grasps, &arms);
        let want = Matrix6::from_diagonal(&Vector6::from(k_o));
        assert!((o.k - want).amax() < 1e-9, "composed K_o {}", o.k);
    }

    #[test]
    fn an_object_stiffness_below_the_grasp_spread_is_refused_with_the_bound() {
        let e = validate(&with_object_impedance(
            4,
            [800.0, 800.0, 800.0, 94.4, 161.68, 50.0],
        ))
        .unwrap_err();
        for want in [
            "'object_impedance.stiffness'",
            "arm 4",
            "requested 50.0000",
            "176.0800",
        ] {
            assert!(e.contains(want), "'{e}' lacks '{want}'");
        }
        // the mass has its own bound (M_rr must stay positive definite per arm)
        let mut m = with_object_impedance(1, PAPER_OBJECT_STIFFNESS);
        m.object_impedance.mass = vec![24.0, 24.0, 24.0, 3.632, 5.6504, 5.0];
        let e = validate(&m).unwrap_err();
        assert!(e.contains("'object_impedance.mass'"), "{e}");
        // without the team's grasp points there is no split
        let mut m = with_object_impedance(1, PAPER_OBJECT_STIFFNESS);
        m.team.rho = vec![0.39, -0.24, 0.0];
        let e = validate(&m).unwrap_err();
        assert!(
            e.contains("'team.rho'") && e.contains("12 finite values"),
            "{e}"
        );
    }

    #[test]
    fn the_object_orientation_turns_the_block_into_the_arm_root_axes() {
        let k_o = [1600.0, 1600.0, 1600.0, 300.0, 400.0, 500.0];
        let plain = validate(&with_object_impedance(1, k_o))
            .unwrap()
            .impedance
            .gains
            .k;
        // a 180 deg yaw (robot 1 faces -x) leaves the diagonal blocks as they are
        let mut m = with_object_impedance(1, k_o);
        m.object_impedance.object_orientation = vec![0.0, 0.0, 0.0, 1.0];
        let k = validate(&m).unwrap().impedance.gains.k;
        assert!((k - plain).amax() < 1e-9);
        // 90 deg yaw: the object's x axis is the root's y axis
        let h = std::f64::consts::FRAC_1_SQRT_2;
        m.object_impedance.object_orientation = vec![h, 0.0, 0.0, h];
        let k = validate(&m).unwrap().impedance.gains.k;
        assert!(
            (k[(3, 3)] - plain[(4, 4)]).abs() < 1e-9 && (k[(4, 4)] - plain[(3, 3)]).abs() < 1e-9
        );
        assert!((k[(5, 5)] - plain[(5, 5)]).abs() < 1e-9);
    }
}

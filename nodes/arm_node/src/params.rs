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
use coop_runtime::params::{Param, ParamStore, ParamView};
use coop_runtime::NodeBuilder;
use nalgebra::{Matrix3, Matrix6, Quaternion, UnitQuaternion, Vector3, Vector6};

/// Reads parameter values from the validator's proposed view or from the committed store.
pub trait ParamSource {
    fn f64(&self, n: &str) -> Option<f64>;
    fn f64s(&self, n: &str) -> Option<Vec<f64>>;
    fn i64(&self, n: &str) -> Option<i64>;
    fn bool(&self, n: &str) -> Option<bool>;
    fn string(&self, n: &str) -> Option<String>;
}

impl ParamSource for ParamView<'_> {
    fn f64(&self, n: &str) -> Option<f64> {
        ParamView::f64(self, n)
    }
    fn f64s(&self, n: &str) -> Option<Vec<f64>> {
        self.f64_array(n).map(|s| s.to_vec())
    }
    fn i64(&self, n: &str) -> Option<i64> {
        ParamView::i64(self, n)
    }
    fn bool(&self, n: &str) -> Option<bool> {
        ParamView::bool(self, n)
    }
    fn string(&self, n: &str) -> Option<String> {
        self.str(n).map(|s| s.to_string())
    }
}

impl ParamSource for ParamStore {
    fn f64(&self, n: &str) -> Option<f64> {
        self.get_f64(n)
    }
    fn f64s(&self, n: &str) -> Option<Vec<f64>> {
        self.get_f64_array(n)
    }
    fn i64(&self, n: &str) -> Option<i64> {
        self.get_i64(n)
    }
    fn bool(&self, n: &str) -> Option<bool> {
        self.get_bool(n)
    }
    fn string(&self, n: &str) -> Option<String> {
        self.get_string(n)
    }
}

/// Paper section IV-B impedance: `M = diag(6 I3, 0.5 I3)`, `D = diag(200 I3, 10 I3)`, `K = diag(200 I3, 10 I3)`.
pub const PAPER_MASS: [f64; 6] = [6.0, 6.0, 6.0, 0.5, 0.5, 0.5];
pub const PAPER_DAMPING: [f64; 6] = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0];
pub const PAPER_STIFFNESS: [f64; 6] = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0];

/// The object impedance (27) the paper's arms compose on the paper's grasp (equal shares):
/// `M_o = diag(24 I3; 2 + 6 s)`, `D_o = diag(800 I3; 40 + 200 s)`, `K_o` as `D_o`, with the grasp spread
/// `s = (sum y_i^2, sum x_i^2, sum x_i^2 + y_i^2) = (0.272, 0.6084, 0.8804) m^2`. With these defaults,
/// `object_impedance.enabled` gives back `PAPER_*` for every arm.
pub const PAPER_OBJECT_MASS: [f64; 6] = [24.0, 24.0, 24.0, 3.632, 5.6504, 7.2824];
pub const PAPER_OBJECT_DAMPING: [f64; 6] = [800.0, 800.0, 800.0, 94.4, 161.68, 216.08];
pub const PAPER_OBJECT_STIFFNESS: [f64; 6] = PAPER_OBJECT_DAMPING;

/// Declares every parameter of the arm node, and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    let b = declare_options(b); // issue 9 options (off by default)
    b.declare(Param::string("mode", "lockstep").read_only().description("lockstep | realtime"))
        .declare(Param::f64("ts", 0.001).range(1e-5, 0.1, 0.0).read_only().description("Sample time Ts [s] (same in every node)"))
        .declare(Param::i64("arm_id", 1).int_range(1, 64, 0).read_only().description("1-based paper index i"))
        .declare(Param::string("platform", "platform1").read_only().description("Platform namespace: compensation from /{platform}/ee_compensation, ee_pose frame_id"))
        .declare(Param::string("urdf", "").read_only().description("Robot description file (URDF path)"))
        .declare(Param::string("root_link", "base_link").read_only().description("Arm chain root (the platform frame)"))
        .declare(Param::string("tip_link", "left_lwr_ee").read_only().description("End-effector (grasp) link"))
        .declare(Param::string("sensor_link", "left_lwr_ft_sensor").read_only().description("F/T sensor link (frame of the wrench)"))
        .declare(Param::f64_array("grasp.rho", &[0.39, -0.24, 0.0]).description("Estimated grasp point rho_i [m], object frame").constraints("3 finite values"))
        .declare(Param::f64_array("grasp.eta", &[0.0, 0.0, 0.0, 1.0]).description("Estimated grasp orientation eta_i (w, x, y, z), end effector in the object frame").constraints("unit quaternion (norm within 1e-2 of 1)"))
        .declare(Param::i64("n_arms", 4).int_range(1, 64, 0).description("Number of arms holding the object (N of (25))"))
        .declare(Param::f64("object.mass", 3.2).range(0.0, 1000.0, 0.0).description("Object mass m_o [kg]"))
        .declare(Param::bool("gravity_compensation", true).description("Subtract the object weight share f_i,g (section III-A)"))
        .declare(Param::f64_array("impedance.mass", &PAPER_MASS).description("diag M_i of (28), (linear kg; angular kg m^2), arm root axes").constraints("6 values > 0; discrete impedance stable at ts"))
        .declare(Param::f64_array("impedance.damping", &PAPER_DAMPING).description("diag D_i of (28), (N s/m; N m s/rad)").constraints("6 values >= 0; discrete impedance stable at ts"))
        .declare(Param::f64_array("impedance.stiffness", &PAPER_STIFFNESS).description("diag K_i of (28), (N/m; N m/rad)").constraints("6 values > 0; discrete impedance stable at ts"))
        .declare(Param::f64("ik.gain", 50.0).range(0.0, 1e5, 0.0).description("CLIK task error gain K_p [1/s]").constraints("ik.gain * ts < 2"))
        .declare(Param::f64("ik.damping_max", 0.05).range(0.0, 10.0, 0.0).description("Maximum damped-least-squares damping lambda_max"))
        .declare(Param::f64("ik.sigma_threshold", 0.05).range(1e-9, 10.0, 0.0).description("Smallest singular value below which damping starts"))
        .declare(Param::f64("ik.nullspace_gain", 0.5).range(0.0, 1e3, 0.0).description("Gain of the joint-range criterion in the null space"))
        .declare(Param::f64("stale_timeout", 0.1).range(0.0, 3600.0, 0.0).description("Realtime: hold the last reference when the desired twist or the compensation is older than this [s of step time]"))
        .declare(Param::f64("tool.mass", 0.0).range(0.0, 100.0, 0.0).description("Mass between sensor and grasp counted in the wrench [kg], removed"))
        .declare(Param::f64_array("tool.com", &[0.0, 0.0, 0.0]).description("Its centre of mass in the sensor frame [m]"))
        .declare(Param::bool("object_impedance.enabled", false).description("Issue 9: derive this arm's impedance (28) from the desired object impedance (M_o, D_o, K_o) and team.rho (coop_control::object_impedance); impedance.* are then ignored"))
        .declare(Param::f64_array("object_impedance.mass", &PAPER_OBJECT_MASS).description("diag M_o (translational kg; rotational kg m^2), object frame at the centre of mass").constraints("6 finite values; rotational part above the grasp spread"))
        .declare(Param::f64_array("object_impedance.damping", &PAPER_OBJECT_DAMPING).description("diag D_o (N s/m; N m s/rad)").constraints("6 finite values; rotational part at least the grasp spread"))
        .declare(Param::f64_array("object_impedance.stiffness", &PAPER_OBJECT_STIFFNESS).description("diag K_o (N/m; N m/rad)").constraints("6 finite values; rotational part at least the grasp spread (paper grasp, 800 N/m: 176.08 N m/rad about z)"))
        .declare(Param::f64_array("object_impedance.object_orientation", &[1.0, 0.0, 0.0, 0.0]).description("Orientation (w, x, y, z) of the object frame in this arm's root frame, the axes the arm impedance is expressed in (a 180 deg yaw leaves diagonal blocks unchanged)").constraints("unit quaternion (norm within 1e-2 of 1)"))
        .declare(Param::f64("object_impedance.coupling_tolerance", 1e-6).range(0.0, 1.0, 0.0).description("Relative translation-rotation coupling accepted when the share-weighted grasp centroid is off the centre of mass"))
        .validator(|v: &ParamView<'_>| validate(v).map(|_| ()))
}

/// Declares the issue-9 option parameters (read-only: chosen at start), read by
/// `crate::options::Options::from_params`.
fn declare_options(b: NodeBuilder) -> NodeBuilder {
    b.declare(Param::bool("internal_force_feedback.enabled", false).read_only().description("Integral action on the internal wrench (issue 9); needs /object/internal_wrench and team.rho"))
        .declare(Param::f64("internal_force_feedback.gain", 2.0).range(0.0, 100.0, 0.0).read_only().description("k_I [1/s]: inverse time constant of the internal-force decay"))
        .declare(Param::f64("internal_force_feedback.max_translation", 0.05).range(0.0, 1.0, 0.0).read_only().description("Anti-windup clamp of the reference offset [m]"))
        .declare(Param::f64("internal_force_feedback.max_rotation", 0.1).range(0.0, 3.0, 0.0).read_only().description("Anti-windup clamp of the reference rotation [rad]"))
        .declare(Param::bool("grasp_estimation.enabled", false).read_only().description("Online estimation of this arm's grasp (issue 9); needs /object/internal_wrench and team.rho"))
        .declare(Param::bool("grasp_estimation.orientation", true).read_only().description("Estimate eta_i"))
        .declare(Param::bool("grasp_estimation.position", true).read_only().description("Estimate rho_i"))
        .declare(Param::f64("grasp_estimation.gain_orientation", 3.0).range(0.0, 1e4, 0.0).read_only().description("gamma_eta [rad/J]"))
        .declare(Param::f64("grasp_estimation.gain_position", 3.0).range(0.0, 1e4, 0.0).read_only().description("gamma_rho [m/(N rad)]"))
        .declare(Param::f64("grasp_estimation.dead_zone_force", 0.3).range(0.0, 100.0, 0.0).read_only().description("Dead zone on the internal force error [N]"))
        .declare(Param::f64("grasp_estimation.dead_zone_torque", 0.03).range(0.0, 100.0, 0.0).read_only().description("Dead zone on the internal torque error [N m]"))
        .declare(Param::f64("grasp_estimation.washout_time_constant", 0.0).range(0.0, 1e3, 0.0).read_only().description("Washout (high-pass) time constant on the internal wrench error [s]: removes constant internal forces (grip squeeze, sag); 0: off"))
        .declare(Param::f64("grasp_estimation.converged_tolerance_orientation", 0.5).range(0.0, 180.0, 0.0).read_only().description("Orientation resolution the motion must give before the estimate counts as converged [deg]"))
        .declare(Param::f64("grasp_estimation.converged_tolerance_position", 0.01).range(0.0, 10.0, 0.0).read_only().description("Grasp-point resolution the motion must give before the estimate counts as converged [m]"))
        .declare(Param::f64("grasp_estimation.max_angle", 10.0).range(0.0, 179.0, 0.0).read_only().description("Cone half-angle about the nominal eta [deg]"))
        .declare(Param::f64("grasp_estimation.max_distance", 0.15).range(0.0, 10.0, 0.0).read_only().description("Ball radius about the nominal rho [m]"))
        .declare(Param::bool("grasp_estimation.reference_arm", false).read_only().description("Freeze this arm at its nominal grasp (the common mode is not observable)"))
        .declare(Param::i64("grasp_estimation.reference_arm_id", 0).int_range(0, 64, 0).read_only().description("arm_id of the team's reference arm (the one with reference_arm), the same on every arm; 0: not named (a warning: with every arm estimating the estimates diverge)"))
        .declare(Param::f64("grasp_estimation.converged_time", 2.0).range(0.0, 1e3, 0.0).read_only().description("Excited time the update must stay small to count as converged [s]"))
        .declare(Param::i64("grasp_estimation.publish_every", 10).int_range(1, 100000, 0).read_only().description("Publish /{arm}/grasp_estimate every n steps"))
        .declare(Param::f64_array("team.rho", &[]).read_only().description("Grasp points of every arm of the team, 3 per arm in arm_id order (object frame) [m]; needed by the options").constraints("3 x n_arms finite values"))
        .declare(Param::f64_array("load_share", &[]).read_only().description("Capacity shares of the object load, one per arm in arm_id order (empty: equal, the paper's)").constraints("n_arms values >= 0, not all zero"))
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

fn arr<const L: usize>(s: &dyn ParamSource, n: &str) -> Result<[f64; L], String> {
    let v = s
        .f64s(n)
        .ok_or_else(|| format!("parameter '{n}' missing"))?;
    if v.len() != L {
        return Err(format!("parameter '{n}' needs {L} values, got {}", v.len()));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("parameter '{n}'[{i}] is not finite"));
    }
    let mut a = [0.0; L];
    a.copy_from_slice(&v);
    Ok(a)
}

fn num(s: &dyn ParamSource, n: &str) -> Result<f64, String> {
    let x = s.f64(n).ok_or_else(|| format!("parameter '{n}' missing"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("parameter '{n}' is not finite"))
    }
}

/// Validates a (proposed) parameter state and prepares the tunables.
pub fn validate(s: &dyn ParamSource) -> Result<Tunables, String> {
    Mode::parse(&s.string("mode").unwrap_or_default())?;
    let ts = num(s, "ts")?;
    let rho = arr::<3>(s, "grasp.rho")?;
    let eta = arr::<4>(s, "grasp.eta")?;
    let qn = Quaternion::new(eta[0], eta[1], eta[2], eta[3]);
    if (qn.norm() - 1.0).abs() > 1e-2 {
        return Err(format!(
            "parameter 'grasp.eta' (w, x, y, z) = {eta:?} is not a unit quaternion (norm {:.4})",
            qn.norm()
        ));
    }
    let n_arms = s.i64("n_arms").ok_or("parameter 'n_arms' missing")?;
    if n_arms < 1 {
        return Err(format!("parameter 'n_arms' must be >= 1, got {n_arms}"));
    }
    let gains = if s.bool("object_impedance.enabled").unwrap_or(false) {
        arm_impedance_from_object(s, n_arms as usize)?
    } else {
        let m = arr::<6>(s, "impedance.mass")?;
        let d = arr::<6>(s, "impedance.damping")?;
        let k = arr::<6>(s, "impedance.stiffness")?;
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
    let ik_gain = num(s, "ik.gain")?;
    if ik_gain * ts >= 2.0 {
        return Err(format!("parameter 'ik.gain' = {ik_gain} makes the discrete CLIK loop unstable at ts = {ts} s (need ik.gain * ts < 2)"));
    }
    Ok(Tunables {
        grasp: GraspGeometry::new(Vector3::from(rho), UnitQuaternion::from_quaternion(qn)),
        n_arms: n_arms as usize,
        object_mass: num(s, "object.mass")?,
        gravity_compensation: s
            .bool("gravity_compensation")
            .ok_or("parameter 'gravity_compensation' missing")?,
        impedance,
        ik_gain,
        ik_damping_max: num(s, "ik.damping_max")?,
        ik_sigma_threshold: num(s, "ik.sigma_threshold")?,
        ik_nullspace_gain: num(s, "ik.nullspace_gain")?,
        stale_timeout: num(s, "stale_timeout")?,
        tool_mass: num(s, "tool.mass")?,
        tool_com: Vector3::from(arr::<3>(s, "tool.com")?),
    })
}

/// This arm's impedance (28) from the desired object impedance (issue 9, item 4): the per-arm block of
/// `coop_control::object_impedance::arm_impedances_from_object` for the team's grasp points `team.rho`
/// and shares (`load_share`, equal without it), in object axes, turned into this arm's root axes with
/// `object_impedance.object_orientation` (`X_b = R_bo X_o R_bo^T`). A refusal names the parameter and the
/// library's reason (e.g. a rotational stiffness below the grasp-spread bound).
fn arm_impedance_from_object(s: &dyn ParamSource, n: usize) -> Result<ImpedanceGains, String> {
    let index = (s.i64("arm_id").unwrap_or(1) - 1).max(0) as usize;
    if index >= n {
        return Err(format!(
            "parameter 'arm_id' = {} is outside the team of n_arms = {n}",
            index + 1
        ));
    }
    let rho = s.f64s("team.rho").unwrap_or_default();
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
    let mut shares = s.f64s("load_share").unwrap_or_default();
    if shares.is_empty() {
        shares = vec![1.0; n];
    } else if shares.len() != n {
        return Err(format!(
            "parameter 'load_share' needs one share per arm (n_arms = {n}), got {}",
            shares.len()
        ));
    }
    let o = arr::<4>(s, "object_impedance.object_orientation")?;
    let q = Quaternion::new(o[0], o[1], o[2], o[3]);
    if (q.norm() - 1.0).abs() > 1e-2 {
        return Err(format!("parameter 'object_impedance.object_orientation' (w, x, y, z) = {o:?} is not a unit quaternion (norm {:.4})", q.norm()));
    }
    let r_bo = UnitQuaternion::from_quaternion(q)
        .to_rotation_matrix()
        .into_inner();
    let tol = s.f64("object_impedance.coupling_tolerance").unwrap_or(1e-6);
    let m = arr::<6>(s, "object_impedance.mass")?;
    let d = arr::<6>(s, "object_impedance.damping")?;
    let k = arr::<6>(s, "object_impedance.stiffness")?;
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
    use std::collections::HashMap;

    #[derive(Default)]
    struct Map(HashMap<&'static str, coop_runtime::params::ParamValue>);
    impl ParamSource for Map {
        fn f64(&self, n: &str) -> Option<f64> {
            match self.0.get(n)? {
                coop_runtime::params::ParamValue::Double(x) => Some(*x),
                _ => None,
            }
        }
        fn f64s(&self, n: &str) -> Option<Vec<f64>> {
            match self.0.get(n)? {
                coop_runtime::params::ParamValue::DoubleArray(x) => Some(x.clone()),
                _ => None,
            }
        }
        fn i64(&self, n: &str) -> Option<i64> {
            match self.0.get(n)? {
                coop_runtime::params::ParamValue::Integer(x) => Some(*x),
                _ => None,
            }
        }
        fn bool(&self, n: &str) -> Option<bool> {
            match self.0.get(n)? {
                coop_runtime::params::ParamValue::Boolean(x) => Some(*x),
                _ => None,
            }
        }
        fn string(&self, n: &str) -> Option<String> {
            match self.0.get(n)? {
                coop_runtime::params::ParamValue::String(x) => Some(x.clone()),
                _ => None,
            }
        }
    }

    fn paper() -> Map {
        use coop_runtime::params::ParamValue as V;
        let mut m = Map::default();
        for (k, v) in [
            ("mode", V::String("lockstep".into())),
            ("ts", V::Double(0.001)),
            ("grasp.rho", V::DoubleArray(vec![-0.39, 0.28, 0.0])),
            ("grasp.eta", V::DoubleArray(vec![0.999, 0.0, 0.0, 0.0436])),
            ("impedance.mass", V::DoubleArray(PAPER_MASS.to_vec())),
            ("impedance.damping", V::DoubleArray(PAPER_DAMPING.to_vec())),
            (
                "impedance.stiffness",
                V::DoubleArray(PAPER_STIFFNESS.to_vec()),
            ),
            ("ik.gain", V::Double(50.0)),
            ("n_arms", V::Integer(4)),
            ("object.mass", V::Double(3.2)),
            ("gravity_compensation", V::Boolean(true)),
            ("ik.damping_max", V::Double(0.05)),
            ("ik.sigma_threshold", V::Double(0.05)),
            ("ik.nullspace_gain", V::Double(0.5)),
            ("stale_timeout", V::Double(0.1)),
            ("tool.mass", V::Double(0.0)),
            ("tool.com", V::DoubleArray(vec![0.0; 3])),
        ] {
            m.0.insert(k, v);
        }
        m
    }

    #[test]
    fn paper_parameters_validate_and_bad_ones_name_the_reason() {
        use coop_runtime::params::ParamValue as V;
        let t = validate(&paper()).unwrap();
        assert!(t.impedance.spectral_radius < 1.0);
        // the biased eta4 (w x y z) is a 5 degree rotation about z
        assert!((t.grasp.eta.angle().to_degrees() - 5.0).abs() < 0.01);
        let cases: [(&str, V, &str); 6] = [
            ("mode", V::String("fast".into()), "mode must be"),
            (
                "grasp.eta",
                V::DoubleArray(vec![1.0, 1.0, 0.0, 0.0]),
                "not a unit quaternion",
            ),
            (
                "impedance.stiffness",
                V::DoubleArray(vec![200.0; 5]),
                "needs 6 values",
            ),
            (
                "impedance.damping",
                V::DoubleArray(vec![0.0; 6]),
                "no damping",
            ),
            (
                "impedance.mass",
                V::DoubleArray(vec![6.0, 6.0, f64::NAN, 0.5, 0.5, 0.5]),
                "'impedance.mass'[2] is not finite",
            ),
            ("ik.gain", V::Double(2500.0), "ik.gain * ts < 2"),
        ];
        for (name, v, why) in cases {
            let mut m = paper();
            m.0.insert(name, v);
            let e = validate(&m).unwrap_err();
            assert!(e.contains(why), "{name}: '{e}' lacks '{why}'");
        }
    }

    fn with_object_impedance(arm_id: i64, k: [f64; 6]) -> Map {
        use coop_runtime::params::ParamValue as V;
        let mut m = paper();
        for (n, v) in [
            ("object_impedance.enabled", V::Boolean(true)),
            ("arm_id", V::Integer(arm_id)),
            (
                "team.rho",
                V::DoubleArray(vec![
                    0.39, -0.24, 0.0, 0.39, 0.24, 0.0, -0.39, -0.28, 0.0, -0.39, 0.28, 0.0,
                ]),
            ),
            (
                "object_impedance.mass",
                V::DoubleArray(PAPER_OBJECT_MASS.to_vec()),
            ),
            (
                "object_impedance.damping",
                V::DoubleArray(PAPER_OBJECT_DAMPING.to_vec()),
            ),
            ("object_impedance.stiffness", V::DoubleArray(k.to_vec())),
            (
                "object_impedance.object_orientation",
                V::DoubleArray(vec![1.0, 0.0, 0.0, 0.0]),
            ),
            ("object_impedance.coupling_tolerance", V::Double(1e-6)),
        ] {
            m.0.insert(n, v);
        }
        // impedance.* are ignored with the object impedance on
        m.0.insert("impedance.stiffness", V::DoubleArray(vec![1.0; 6]));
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
        use coop_runtime::params::ParamValue as V;
        let mut m = with_object_impedance(1, PAPER_OBJECT_STIFFNESS);
        m.0.insert(
            "object_impedance.mass",
            V::DoubleArray(vec![24.0, 24.0, 24.0, 3.632, 5.6504, 5.0]),
        );
        let e = validate(&m).unwrap_err();
        assert!(e.contains("'object_impedance.mass'"), "{e}");
        // without the team's grasp points there is no split
        let mut m = with_object_impedance(1, PAPER_OBJECT_STIFFNESS);
        m.0.insert("team.rho", V::DoubleArray(vec![0.39, -0.24, 0.0]));
        let e = validate(&m).unwrap_err();
        assert!(
            e.contains("'team.rho'") && e.contains("12 finite values"),
            "{e}"
        );
    }

    #[test]
    fn the_object_orientation_turns_the_block_into_the_arm_root_axes() {
        use coop_runtime::params::ParamValue as V;
        let k_o = [1600.0, 1600.0, 1600.0, 300.0, 400.0, 500.0];
        let plain = validate(&with_object_impedance(1, k_o))
            .unwrap()
            .impedance
            .gains
            .k;
        // a 180 deg yaw (robot 1 faces -x) leaves the diagonal blocks as they are
        let mut m = with_object_impedance(1, k_o);
        m.0.insert(
            "object_impedance.object_orientation",
            V::DoubleArray(vec![0.0, 0.0, 0.0, 1.0]),
        );
        let k = validate(&m).unwrap().impedance.gains.k;
        assert!((k - plain).amax() < 1e-9);
        // 90 deg yaw: the object's x axis is the root's y axis
        let h = std::f64::consts::FRAC_1_SQRT_2;
        m.0.insert(
            "object_impedance.object_orientation",
            V::DoubleArray(vec![h, 0.0, 0.0, h]),
        );
        let k = validate(&m).unwrap().impedance.gains.k;
        assert!(
            (k[(3, 3)] - plain[(4, 4)]).abs() < 1e-9 && (k[(4, 4)] - plain[(3, 3)]).abs() < 1e-9
        );
        assert!((k[(5, 5)] - plain[(5, 5)]).abs() < 1e-9);
    }
}

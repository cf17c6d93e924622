//! Online grasp-parameter estimation (issue 9, beyond the paper; cf. its companion paper, ref. 9): per arm,
//! a gradient-type update of the grasp orientation `eta_i` and grasp point `rho_i` from the arm's own
//! commanded velocity (5) and the internal wrench (24) it feels, with a dead zone, a projection onto a
//! cone / ball around the nominal grasp, and a convergence flag.
//!
//! # Error signal and update law (derived)
//! Arm `i` commands the end-effector body twist (5) `xdot_i,d(theta_hat) = R_hat^T (v + omega x rho_hat;
//! omega)` (`R_hat = R_oi` of `eta_hat`, `(v; omega)` the object body twist). With a wrong estimate the
//! commanded pose drifts from the object-compatible one by `d` with `d_dot = xdot_i,d(theta_hat) -
//! xdot_i^* ~ Y theta_tilde` (21), `theta_tilde = theta_hat - theta^*` and the regressor
//! `Y = d xdot_i,d / d theta_hat`. The rigid object holds the end effector, so the impedance (28)
//! deflects by `-d` and the arm feels the internal load (22)
//! `h = -(M d_ddot + D d_dot + K d)` (load on the gripper, [`crate::object`]; quasi-statically `-K d`).
//! The internal-force energy `V = 1/2 h^T K^-1 h = 1/2 d^T K d` changes at the rate
//! `V_dot = d^T K d_dot = -h^T (xdot_i,d(theta_hat) - xdot_i^*)`, and its gradient with respect to the
//! estimate is `dV_dot / d theta_hat = -Y^T h`. The update is the steepest descent of `V_dot`:
//!
//! `theta_hat_dot = gamma Y^T e`, `e = h_int - h_int,d` (the internal wrench error, so that a load
//! distribution's internal target is not mistaken for a grasp error).
//!
//! It is a true descent for the total energy: with
//! `E = 1/2 d_dot^T M d_dot + 1/2 d^T K d + 1/(2 gamma) theta_tilde^T theta_tilde`
//! and `d_dot = Y theta_tilde`, `E_dot = d_dot^T (M d_ddot + K d) - d_dot^T (M d_ddot + D d_dot + K d)
//! = -d_dot^T D d_dot <= 0`: the impedance damping dissipates, the estimate error stays bounded and its
//! excited components (and the drift) go to zero under persistent excitation. (Without `D` the law would
//! only oscillate; the internal-force feedback, [`crate::internal_force_feedback`], adds dissipation.)
//!
//! The regressors, perturbing the estimate as `R_hat exp(delta phi)` (body axes `Sigma_i`) and
//! `rho_hat + delta rho` (object axes), with `(v_i; omega_i) = xdot_i,d` and `e_i = R_hat^T e^o`:
//! - orientation: `d (R_hat^T u) / d delta phi = S(R_hat^T u)`, so `Y_eta = [S(v_i); S(omega_i)]` and
//!   `delta phi_dot = gamma_eta (e_i,f x v_i + e_i,tau x omega_i)`, applied as
//!   `eta_hat <- eta_hat exp(delta phi_dot Ts)`;
//! - grasp point: `d (R_hat^T (omega x rho_hat)) / d rho_hat = R_hat^T S(omega)`, so
//!   `rho_hat_dot = gamma_rho (e^o_f x omega)` (only the part of `rho` orthogonal to `omega` is observable).
//!
//! Check on the paper's case (`eta_4` biased by +5 deg about z, object moving in `+y`): the end effector
//! runs too far in `+x`, the object pushes it back (`e_f` along `-x`), `e_f x v` is along `-z`: the
//! estimate turns back by a negative angle about z.
//!
//! # Dead zone, projection, convergence, common mode
//! - Noise: the error is first low-passed (`filter_time_constant`, first order; 0 disables), then
//!   passed through the dead zone `e_f <- e_f max(0, 1 - dz_f / |e_f|)` (same for the torque):
//!   continuous, zero inside the noise band.
//!
//! # With the internal-force feedback on: pass `e + K_i xi_i + D_i xi_dot_i`
//! The feedback ([`crate::internal_force_feedback`]) relieves the internal force by moving the
//! reference by `xi`: the arm then feels `h = -(M, D, K)(d + xi)` instead of `-(M, D, K) d`. Fed the
//! relieved error, the estimator sees only `~K Y theta_tilde / k_I`: the dead zone masks estimate errors
//! up to `dz k_I / (K |v|)` and the feedback offset winds up against the remaining drift. Adding back
//! `K_i xi` alone restores the error signal but not the dissipation: with `d + xi ~ 0` the damping term
//! `D (d_dot + xi_dot)` vanishes and the (estimate, drift) pair oscillates, slowly. Pass the full relieved
//! wrench, `e + K_i xi_i + D_i xi_dot_i` in object axes
//! ([`crate::internal_force_feedback::InternalForceFeedbackState::relieved_wrench`] rotated by
//! `R_bo^T`): the estimator then converges as without the feedback, and `xi` returns to zero once the
//! estimate is right. Measured on the 5 m straight transport with a 5 deg bias (tests/integration/team_options.rs,
//! k_I = 0.5 / 2 1/s): within 0.5 deg after 1.2 / 1.2 s with `e + K xi + D xi_dot` (path error 2 mm),
//! 1.3 / 12.3 s with `e + K xi`; with `e` alone the estimate stays 0.40 / 1.26 deg off and the object
//! path error reaches 24 / 46 mm.
//!
//! # Observability
//! Only the components of `theta_tilde` that change the commanded velocity are seen: `rho` orthogonal
//! to `omega`, `eta` about axes not parallel to the commanded velocity. With a constant body twist (an
//! arc about a fixed vertical axis, a straight line) a yaw error and a planar grasp-point error are not
//! separable: `- delta yaw z x v_g + omega z x delta rho` vanishes on a line of `(delta yaw, delta rho)`.
//! On such motions estimate one of the two (`estimate_orientation` / `estimate_position`); with both on
//! the internal force is still removed, but the estimate settles on that line.
//! - Projection: after each update the relative rotation `eta_nom^-1 eta_hat` is limited to
//!   `max_angle` (a cone about the nominal grasp, along the geodesic) and `|rho_hat - rho_nom|` to
//!   `max_distance` (a ball).
//! - Convergence: a still estimate is not a known one (the dead zone holds it still at any error the
//!   motion has not yet made visible). The estimator keeps a persistency-of-excitation measure, the mean
//!   squared regressor over `converged_time` (first order): `|v_i|^2` for the orientation (force part
//!   of `Y_eta`), `|omega|^2` for the grasp point. An error `delta` drifts the grasp by `|Y delta|` per
//!   second and builds the internal force `K |Y delta| T` over the estimator's memory `T` (the washout's
//!   time constant, else `converged_time`); it shows only above the dead zone, so the motion resolves
//!   `delta_min = dz_f / (K T |Y|_rms)` (`resolution_*` of the output, `stiffness` = `K`).
//!   `converged` once, for `converged_time` seconds of **excited** motion (commanded speed or rate
//!   above the `min_excitation_*` thresholds): every estimated parameter is resolved to its
//!   `converged_tolerance_*`, the residual force (after filter and washout) is under twice the dead
//!   zone, the **mean** update rates (low-passed over `converged_time / 4`: a dithering estimate counts
//!   as settled, a drifting one does not) stay below `converged_rate_*`, and the projection is not
//!   acting. Unexcited samples neither count nor reset. A parameter the motion cannot see (the grasp
//!   point on a straight line) is never resolved: estimate only what the motion excites.
//!   [`EstimatorPhase`] says which of these holds (reference, unexcited, adapting, settling, converged,
//!   projected, input rejected).
//!
//! # Constant internal forces: the washout
//! A real team holds internal forces that are no grasp error: a grip squeeze, the vertical preload of
//! the gravity compensation's sag, sensor offsets (about 1.4 N on arm 4 of the node suite at rest).
//! A grasp error produces a **growing** internal force (the drift accumulates), a preload a constant
//! one. Hiding the preload in a wide dead zone (2.5 N) also hides the estimate error up to
//! `dz / (K |Y| T)`, and at the dead-zone edge the law (an oscillator in (estimate error, drift)) keeps
//! `|K d| = dz` and only trades the error between directions (measured: 5 m transport, the error
//! traded between pitch and yaw for 50 s at 1.1-1.4 deg; arc, stalled at 1.48 cm). The washout
//! (`washout_time_constant` `tau_w`, a first-order high-pass on the filtered error) removes the constant
//! part instead, and the slow part follows the error exactly while the motion is unexcited (a force at
//! rest is a preload); a drift ramp `r` passes as `r tau_w`, so near convergence the update becomes
//! first order, `delta_dot ~ -gamma K tau_w |Y|^2 delta`, without the oscillation, and the dead zone
//! only needs to cover the sensor noise. Node suite, same runs, dead zone 0.3 N, `tau_w` = 10 s: 0.38 deg
//! (within 0.5 deg after 7.7 s) and 0.36 cm.
//! - Common mode: rotating (or shifting) all grasps together is a rigid re-labelling of the object
//!   frame: it produces no internal wrench and cannot be estimated; left free, the estimates of all arms
//!   share the correction of one arm's bias. Set `reference_arm` on one arm to freeze it at its nominal
//!   grasp (its estimate is always reported converged); the others then converge relative to it.
//!
//! Per step: a few 3-vector products and one quaternion exponential; nothing allocates.

use crate::errors::ControlError;
use crate::grasp::{desired_ee_velocity, GraspGeometry};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// Parameters of the grasp estimator of one arm (validate with [`Self::validate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspEstimationParams {
    /// Sample time (s).
    pub ts: f64,
    /// Nominal grasp `(rho_nom, eta_nom)` (object frame): the start of the estimate and the centre of
    /// the projection.
    pub nominal: GraspGeometry,
    /// Estimate the orientation `eta` / the grasp point `rho`.
    pub estimate_orientation: bool,
    pub estimate_position: bool,
    /// `gamma_eta` (rad/J: rad/s per N m/s of `e_f x v`).
    pub gain_orientation: f64,
    /// `gamma_rho` (m/(N rad): m/s per N rad/s of `e_f x omega`).
    pub gain_position: f64,
    /// Time constant (s) of the first-order low-pass on the internal wrench error (0: none).
    pub filter_time_constant: f64,
    /// Time constant `tau_w` (s) of the washout (first-order high-pass) on the internal wrench error
    /// (0: none, the error itself drives the update). See "Constant internal forces".
    pub washout_time_constant: f64,
    /// Dead zone on the (filtered) internal force error (N) and torque error (N m).
    pub dead_zone_force: f64,
    pub dead_zone_torque: f64,
    /// Cone half-angle about `eta_nom` (rad) and ball radius about `rho_nom` (m).
    pub max_angle: f64,
    pub max_distance: f64,
    /// Freeze this arm at its nominal grasp (removes the unobservable common mode).
    pub reference_arm: bool,
    /// Convergence thresholds on the mean update rates (rad/s, m/s) and the time they must hold (s).
    pub converged_rate_orientation: f64,
    pub converged_rate_position: f64,
    pub converged_time: f64,
    /// Motion needed for a sample to count towards convergence: commanded grasp-point speed (m/s) or
    /// object rotation rate (rad/s).
    pub min_excitation_speed: f64,
    pub min_excitation_rate: f64,
    /// Translational stiffness (N/m) that turns a grasp-point drift into internal force (the arm's
    /// impedance stiffness `K_i`): with the dead zone it gives the estimate's resolution.
    pub stiffness: f64,
    /// Resolution the motion must give before the estimate may be called converged: orientation (rad)
    /// and grasp point (m). See "Convergence".
    pub converged_tolerance_orientation: f64,
    pub converged_tolerance_position: f64,
}

impl GraspEstimationParams {
    /// Defaults for the paper's team (4 arms, `K = 200 N/m`, speeds ~0.1 m/s): orientation and
    /// position estimation on, cone 10 deg, ball 15 cm, error low-pass 50 ms, dead zone 0.1 N / 0.01 N m,
    /// converged below
    /// 0.1 deg/s and 1 mm/s for 2 s of motion faster than 1 cm/s or 0.02 rad/s.
    pub fn new(ts: f64, nominal: GraspGeometry) -> Self {
        GraspEstimationParams {
            ts,
            nominal,
            estimate_orientation: true,
            estimate_position: true,
            gain_orientation: 3.0,
            gain_position: 3.0,
            filter_time_constant: 0.05,
            washout_time_constant: 0.0,
            dead_zone_force: 0.1,
            dead_zone_torque: 0.01,
            max_angle: 10f64.to_radians(),
            max_distance: 0.15,
            reference_arm: false,
            converged_rate_orientation: 0.1f64.to_radians(),
            converged_rate_position: 0.001,
            converged_time: 2.0,
            min_excitation_speed: 0.01,
            min_excitation_rate: 0.02,
            stiffness: 200.0,
            converged_tolerance_orientation: 0.5f64.to_radians(),
            converged_tolerance_position: 0.01,
        }
    }

    /// Refuse non-finite or negative values with the parameter's name.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(ControlError::param(
                "grasp_estimation.ts",
                format!("must be a positive sample time, got {}", self.ts),
            ));
        }
        if self.nominal.rho.iter().any(|x| !x.is_finite())
            || self.nominal.eta.coords.iter().any(|x| !x.is_finite())
        {
            return Err(ControlError::param(
                "grasp_estimation.nominal",
                "non-finite grasp",
            ));
        }
        for (name, v) in [
            ("grasp_estimation.gain_orientation", self.gain_orientation),
            ("grasp_estimation.gain_position", self.gain_position),
            (
                "grasp_estimation.filter_time_constant",
                self.filter_time_constant,
            ),
            ("grasp_estimation.dead_zone_force", self.dead_zone_force),
            ("grasp_estimation.dead_zone_torque", self.dead_zone_torque),
            ("grasp_estimation.max_angle", self.max_angle),
            ("grasp_estimation.max_distance", self.max_distance),
            (
                "grasp_estimation.converged_rate_orientation",
                self.converged_rate_orientation,
            ),
            (
                "grasp_estimation.converged_rate_position",
                self.converged_rate_position,
            ),
            ("grasp_estimation.converged_time", self.converged_time),
            (
                "grasp_estimation.min_excitation_speed",
                self.min_excitation_speed,
            ),
            (
                "grasp_estimation.min_excitation_rate",
                self.min_excitation_rate,
            ),
            (
                "grasp_estimation.washout_time_constant",
                self.washout_time_constant,
            ),
            (
                "grasp_estimation.converged_tolerance_orientation",
                self.converged_tolerance_orientation,
            ),
            (
                "grasp_estimation.converged_tolerance_position",
                self.converged_tolerance_position,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::param(
                    name,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(ControlError::param(
                "grasp_estimation.stiffness",
                format!("must be a positive stiffness, got {}", self.stiffness),
            ));
        }
        if self.max_angle >= std::f64::consts::PI {
            return Err(ControlError::param(
                "grasp_estimation.max_angle",
                format!("must be below pi (a cone), got {}", self.max_angle),
            ));
        }
        Ok(())
    }
}

/// What the estimator is doing (published with each estimate, see "Convergence").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EstimatorPhase {
    /// Frozen at the nominal grasp (`reference_arm`).
    Reference,
    /// The motion does not resolve the estimated parameters to the tolerance (too slow, or not long
    /// enough): the estimate is held, not known.
    #[default]
    Unexcited,
    /// The error is outside the dead zone: the estimate moves.
    Adapting,
    /// Excited, resolved, inside the dead zone and still: counting towards `converged_time`.
    Settling,
    /// Settled for `converged_time` of excited, resolved motion.
    Converged,
    /// Held on the cone / ball by the projection.
    Projected,
    /// A non-finite input was ignored.
    InputRejected,
}

impl EstimatorPhase {
    /// Lower-case name (diagnostics, records).
    pub fn name(self) -> &'static str {
        match self {
            EstimatorPhase::Reference => "reference",
            EstimatorPhase::Unexcited => "unexcited",
            EstimatorPhase::Adapting => "adapting",
            EstimatorPhase::Settling => "settling",
            EstimatorPhase::Converged => "converged",
            EstimatorPhase::Projected => "projected",
            EstimatorPhase::InputRejected => "input_rejected",
        }
    }
}

/// Mutable state of the estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspEstimationState {
    /// Current estimate `(rho_hat, eta_hat)`.
    pub estimate: GraspGeometry,
    /// Excited time (s) the update rates have stayed below the thresholds.
    pub settled_time: f64,
    pub converged: bool,
    /// Low-passed internal wrench error (object axes).
    pub filtered_error: Vector6<f64>,
    /// Mean update rates (low-passed over `converged_time / 4`): orientation (rad/s, body axes) and
    /// grasp point (m/s, object axes).
    pub mean_rate_orientation: Vector3<f64>,
    pub mean_rate_position: Vector3<f64>,
    /// Slow part of the filtered error (the washout's low-pass; object axes).
    pub washout: Vector6<f64>,
    /// Persistency of excitation: mean squared regressor over `converged_time` (first-order), for the
    /// orientation (`|v_i|^2`, (m/s)^2) and the grasp point (`|omega|^2`, (rad/s)^2).
    pub excitation_orientation: f64,
    pub excitation_position: f64,
    pub phase: EstimatorPhase,
}

impl GraspEstimationState {
    /// Start at the nominal grasp.
    pub fn new(p: &GraspEstimationParams) -> Self {
        GraspEstimationState {
            estimate: p.nominal,
            settled_time: 0.0,
            converged: p.reference_arm,
            filtered_error: Vector6::zeros(),
            mean_rate_orientation: Vector3::zeros(),
            mean_rate_position: Vector3::zeros(),
            washout: Vector6::zeros(),
            excitation_orientation: 0.0,
            excitation_position: 0.0,
            phase: if p.reference_arm {
                EstimatorPhase::Reference
            } else {
                EstimatorPhase::Unexcited
            },
        }
    }
    /// Angle (rad) between the estimate and the nominal orientation.
    pub fn angle_from_nominal(&self, p: &GraspEstimationParams) -> f64 {
        (p.nominal.eta.inverse() * self.estimate.eta).angle()
    }
    /// `rho_hat - rho_nom` (m).
    pub fn offset_from_nominal(&self, p: &GraspEstimationParams) -> Vector3<f64> {
        self.estimate.rho - p.nominal.rho
    }
}

/// Output of one estimator step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspEstimationOutput {
    /// Estimate after the update (use it for (5) from the next cycle on).
    pub estimate: GraspGeometry,
    pub converged: bool,
    /// Update rates `|delta phi_dot|` (rad/s) and `|rho_hat_dot|` (m/s) of this step (before the
    /// projection).
    pub rate_orientation: f64,
    pub rate_position: f64,
    /// Norms of the mean applied rates the convergence flag is judged on (rad/s, m/s).
    pub mean_rate_orientation: f64,
    pub mean_rate_position: f64,
    /// Size of this step's change of `rho_hat` (m) (`GraspEstimate.residual`).
    pub position_step: f64,
    /// The motion was fast enough to count towards convergence.
    pub excited: bool,
    /// The error was inside the dead zone (no update).
    pub in_dead_zone: bool,
    /// The projection onto the cone / ball was active.
    pub projected: bool,
    /// A non-finite input was ignored (no update).
    pub input_rejected: bool,
    /// Smallest orientation error (rad) / grasp-point error (m) the recent motion makes visible through
    /// the dead zone (infinite without motion); convergence needs it below the tolerance.
    pub resolution_orientation: f64,
    pub resolution_position: f64,
    /// Norm of the force error the update sees (after filter and washout, before the dead zone; N).
    pub residual_force: f64,
    pub phase: EstimatorPhase,
}

#[inline]
fn dead_zone(x: Vector3<f64>, dz: f64) -> Vector3<f64> {
    let n = x.norm();
    if n <= dz {
        Vector3::zeros()
    } else {
        x * (1.0 - dz / n)
    }
}

/// One estimator step. `object_twist`: the commanded object body twist `xdot_obj,d^o` (object axes,
/// as the arm gets it); `internal_error`: this arm's internal wrench minus its target,
/// `f_int,i^o - f_int,d,i^o`, in **object axes** at the grasp point (load on the gripper).
pub fn grasp_estimation_step(
    p: &GraspEstimationParams,
    s: &mut GraspEstimationState,
    object_twist: &Vector6<f64>,
    internal_error: &Vector6<f64>,
) -> GraspEstimationOutput {
    let rejected = object_twist
        .iter()
        .chain(internal_error.iter())
        .any(|x| !x.is_finite());
    let cmd = desired_ee_velocity(&s.estimate, object_twist);
    let v_i = Vector3::new(cmd[0], cmd[1], cmd[2]);
    let w_i = Vector3::new(cmd[3], cmd[4], cmd[5]);
    let omega_o = Vector3::new(object_twist[3], object_twist[4], object_twist[5]);
    let excited = !rejected
        && (v_i.norm() >= p.min_excitation_speed.max(1e-12)
            || omega_o.norm() >= p.min_excitation_rate.max(1e-12));
    let mut out = GraspEstimationOutput {
        estimate: s.estimate,
        converged: s.converged,
        rate_orientation: 0.0,
        rate_position: 0.0,
        mean_rate_orientation: s.mean_rate_orientation.norm(),
        mean_rate_position: s.mean_rate_position.norm(),
        position_step: 0.0,
        excited,
        in_dead_zone: false,
        projected: false,
        input_rejected: rejected,
        resolution_orientation: f64::INFINITY,
        resolution_position: f64::INFINITY,
        residual_force: 0.0,
        phase: s.phase,
    };
    if p.reference_arm {
        out.phase = EstimatorPhase::Reference;
        s.phase = out.phase;
        return out;
    }
    if rejected {
        out.phase = EstimatorPhase::InputRejected;
        return out;
    }
    let a = p.ts / (p.filter_time_constant + p.ts);
    s.filtered_error += (internal_error - s.filtered_error) * a;
    let fe = if p.washout_time_constant > 0.0 {
        // without motion nothing is observable: the slow part follows the error (an internal force at
        // rest is a preload, not a grasp error), so motion starts from a removed offset
        if excited {
            let b = p.ts / (p.washout_time_constant + p.ts);
            s.washout += (s.filtered_error - s.washout) * b;
        } else {
            s.washout = s.filtered_error;
        }
        s.filtered_error - s.washout
    } else {
        s.filtered_error
    };
    out.residual_force = Vector3::new(fe[0], fe[1], fe[2]).norm();
    let e_f_o = dead_zone(Vector3::new(fe[0], fe[1], fe[2]), p.dead_zone_force);
    let e_t_o = dead_zone(Vector3::new(fe[3], fe[4], fe[5]), p.dead_zone_torque);
    out.in_dead_zone = e_f_o == Vector3::zeros() && e_t_o == Vector3::zeros();
    let r_inv = s.estimate.eta.inverse();
    let e_f_i = r_inv * e_f_o;
    let e_t_i = r_inv * e_t_o;

    let mut eta = s.estimate.eta;
    if p.estimate_orientation {
        let dphi = (e_f_i.cross(&v_i) + e_t_i.cross(&w_i)) * p.gain_orientation;
        out.rate_orientation = dphi.norm();
        eta *= UnitQuaternion::from_scaled_axis(dphi * p.ts);
        eta.renormalize_fast();
        let rel = p.nominal.eta.inverse() * eta;
        let ang = rel.angle();
        // (tolerance: an estimate left on the cone by the last projection is not projected again)
        if ang > p.max_angle * (1.0 + 1e-9) + 1e-12 {
            let axis = rel.scaled_axis() / ang;
            eta = p.nominal.eta * UnitQuaternion::from_scaled_axis(axis * p.max_angle);
            out.projected = true;
        }
    }
    let mut rho = s.estimate.rho;
    if p.estimate_position {
        let drho = e_f_o.cross(&omega_o) * p.gain_position;
        out.rate_position = drho.norm();
        rho += drho * p.ts;
        let off = rho - p.nominal.rho;
        let n = off.norm();
        if n > p.max_distance * (1.0 + 1e-9) + 1e-12 {
            rho = p.nominal.rho + off * (p.max_distance / n);
            out.projected = true;
        }
    }
    out.position_step = (rho - s.estimate.rho).norm();
    let applied_w = (s.estimate.eta.inverse() * eta).scaled_axis() / p.ts;
    let applied_v = (rho - s.estimate.rho) / p.ts;
    s.estimate = GraspGeometry::new(rho, eta);

    // persistency of excitation over the window and the resolution it gives through the dead zone:
    // an error delta drifts the grasp by |Y delta| per second; the internal force K |Y delta| T it
    // builds over the memory T (the washout's time constant, else the window) must exceed the dead zone
    let c = p.ts / (p.converged_time + p.ts);
    s.excitation_orientation += (v_i.norm_squared() - s.excitation_orientation) * c;
    s.excitation_position += (omega_o.norm_squared() - s.excitation_position) * c;
    let memory = if p.washout_time_constant > 0.0 {
        p.washout_time_constant
    } else {
        p.converged_time
    };
    let resolution = |x: f64| {
        let seen = p.stiffness * memory * x.max(0.0).sqrt();
        if seen > 0.0 {
            p.dead_zone_force.max(1e-9) / seen
        } else {
            f64::INFINITY
        }
    };
    out.resolution_orientation = resolution(s.excitation_orientation);
    out.resolution_position = resolution(s.excitation_position);
    let resolved = (!p.estimate_orientation
        || out.resolution_orientation <= p.converged_tolerance_orientation)
        && (!p.estimate_position || out.resolution_position <= p.converged_tolerance_position);

    if excited {
        let b = p.ts / (0.25 * p.converged_time + p.ts);
        s.mean_rate_orientation += (applied_w - s.mean_rate_orientation) * b;
        s.mean_rate_position += (applied_v - s.mean_rate_position) * b;
        out.mean_rate_orientation = s.mean_rate_orientation.norm();
        out.mean_rate_position = s.mean_rate_position.norm();
        if !out.projected
            && resolved
            && out.residual_force <= 2.0 * p.dead_zone_force
            && out.mean_rate_orientation <= p.converged_rate_orientation
            && out.mean_rate_position <= p.converged_rate_position
        {
            s.settled_time += p.ts;
        } else {
            s.settled_time = 0.0;
        }
        s.converged = s.settled_time + 1e-9 >= p.converged_time;
    }
    out.phase = if out.projected {
        EstimatorPhase::Projected
    } else if s.converged {
        EstimatorPhase::Converged
    } else if !out.in_dead_zone && (out.rate_orientation > 0.0 || out.rate_position > 0.0) {
        EstimatorPhase::Adapting
    } else if !excited || !resolved {
        EstimatorPhase::Unexcited
    } else {
        EstimatorPhase::Settling
    };
    s.phase = out.phase;
    out.estimate = s.estimate;
    out.converged = s.converged;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> GraspGeometry {
        GraspGeometry::from_paper([-0.39, 0.28, 0.0], [1.0, 0.0, 0.0, 0.0])
    }

    #[test]
    fn paper_bias_direction_turns_the_estimate_back() {
        // estimate biased +5 deg about z, true grasp identity; object moving +y: the object pushes the
        // end effector back in -x (object axes): the update must be a negative rotation about z
        let mut p = GraspEstimationParams::new(0.001, nominal());
        p.nominal.eta = UnitQuaternion::from_euler_angles(0.0, 0.0, 5f64.to_radians());
        p.max_angle = 0.5;
        p.filter_time_constant = 0.0;
        let mut s = GraspEstimationState::new(&p);
        let twist = Vector6::new(0.0, 0.078, 0.0, 0.0, 0.0, 0.0);
        let e = Vector6::new(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let yaw0 = s.estimate.eta.euler_angles().2;
        let out = grasp_estimation_step(&p, &mut s, &twist, &e);
        assert!(s.estimate.eta.euler_angles().2 < yaw0);
        // closed form of the rate: gamma |e_f - dz| |v| (e_f orthogonal to v)
        let expect = p.gain_orientation * (2.0 - p.dead_zone_force) * 0.078;
        assert!(
            (out.rate_orientation - expect).abs() < 1e-3 * expect,
            "{out:?}"
        );
        assert_eq!(out.rate_position, 0.0); // no rotation: rho unobservable
    }

    #[test]
    fn grasp_point_update_direction() {
        // rho_hat too far in +x, object turning +z: the grasp point runs in +y, pushed back in -y
        let mut p = GraspEstimationParams::new(0.001, nominal());
        p.filter_time_constant = 0.0;
        let mut s = GraspEstimationState::new(&p);
        let twist = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.2);
        let e = Vector6::new(0.0, -1.3, 0.0, 0.0, 0.0, 0.0);
        let out = grasp_estimation_step(&p, &mut s, &twist, &e);
        let d = s.offset_from_nominal(&p);
        assert!(d.x < 0.0 && d.y.abs() < 1e-15 && d.z.abs() < 1e-15, "{d}");
        let expect = p.gain_position * (1.3 - p.dead_zone_force) * 0.2;
        assert!((out.rate_position - expect).abs() < 1e-12);
        assert!((out.position_step - expect * 0.001).abs() < 1e-15);
    }

    #[test]
    fn dead_zone_projection_reference_and_convergence() {
        let mut p = GraspEstimationParams::new(0.001, nominal());
        p.converged_time = 0.5;
        let mut s = GraspEstimationState::new(&p);
        let twist = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.3);
        // inside the dead zone: no update; counts towards convergence once the motion resolves the
        // tolerances (the persistency measure builds up over converged_time), then for converged_time
        let small = Vector6::new(0.06, -0.05, 0.0, 0.0, 0.008, 0.0);
        let mut n = 0;
        let mut phases = vec![];
        loop {
            let o = grasp_estimation_step(&p, &mut s, &twist, &small);
            assert!(o.in_dead_zone);
            if phases.last() != Some(&o.phase) {
                phases.push(o.phase);
            }
            n += 1;
            if o.converged {
                break;
            }
            assert!(n < 5000, "{o:?}");
        }
        assert!(n > 500, "converged after {n} steps: needs resolution first");
        assert_eq!(
            phases,
            [
                EstimatorPhase::Unexcited,
                EstimatorPhase::Settling,
                EstimatorPhase::Converged
            ]
        );
        assert_eq!(s.estimate, p.nominal);
        // a large persistent error drives the estimate to the cone and ball boundaries, resets convergence
        let big = Vector6::new(0.0, 50.0, 0.0, 0.0, 0.0, 5.0);
        let mut proj = false;
        for _ in 0..20_000 {
            proj |= grasp_estimation_step(&p, &mut s, &twist, &big).projected;
        }
        assert!(proj && !s.converged);
        assert!(s.angle_from_nominal(&p) <= p.max_angle + 1e-12);
        assert!((s.angle_from_nominal(&p) - p.max_angle).abs() < 1e-9);
        assert!((s.offset_from_nominal(&p).norm() - p.max_distance).abs() < 1e-12);
        // unexcited samples neither count nor reset
        let t0 = s.settled_time;
        grasp_estimation_step(&p, &mut s, &Vector6::zeros(), &small);
        assert_eq!(s.settled_time, t0);
        // reference arm: frozen, always converged
        p.reference_arm = true;
        let mut r = GraspEstimationState::new(&p);
        let o = grasp_estimation_step(&p, &mut r, &twist, &big);
        assert!(o.converged && r.estimate == p.nominal);
        // NaN input is ignored
        let mut q = GraspEstimationState::new(&GraspEstimationParams::new(0.001, nominal()));
        let mut nan = big;
        nan[1] = f64::NAN;
        let o = grasp_estimation_step(&p, &mut q, &twist, &nan);
        assert!(o.input_rejected && q.estimate == p.nominal);
    }

    #[test]
    fn a_dead_zone_hold_on_a_slow_motion_is_not_convergence() {
        // the arc's case: grasp point 11 cm off, 0.05 rad/s, dead zone 2.5 N: for the first seconds the
        // drift has not yet built a force above the dead zone; the estimate is still, but 2.5 N /
        // (200 N/m * 2 s * 0.05 rad/s) = 12.5 cm is the best the motion resolves: not converged
        let mut p = GraspEstimationParams::new(0.001, nominal());
        p.dead_zone_force = 2.5;
        p.estimate_orientation = false;
        let mut s = GraspEstimationState::new(&p);
        let twist = Vector6::new(0.05, 0.0, 0.0, 0.0, 0.0, 0.05);
        for _ in 0..20_000 {
            let o = grasp_estimation_step(
                &p,
                &mut s,
                &twist,
                &Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            );
            assert!(o.in_dead_zone && !o.converged);
            assert_eq!(o.phase, EstimatorPhase::Unexcited);
        }
        let o = grasp_estimation_step(&p, &mut s, &twist, &Vector6::zeros());
        assert!(
            (o.resolution_position - 2.5 / (200.0 * 2.0 * 0.05)).abs() < 1e-3,
            "{o:?}"
        );
        // the same hold with a washout of 10 s (memory 10 s) and a 0.3 N dead zone resolves 6 mm
        p.dead_zone_force = 0.3;
        p.washout_time_constant = 10.0;
        let mut s = GraspEstimationState::new(&p);
        let mut converged_at = None;
        for k in 0..20_000 {
            let o = grasp_estimation_step(&p, &mut s, &twist, &Vector6::zeros());
            if o.converged && converged_at.is_none() {
                converged_at = Some(k);
            }
        }
        let o = grasp_estimation_step(&p, &mut s, &twist, &Vector6::zeros());
        assert!(
            (o.resolution_position - 0.3 / (200.0 * 10.0 * 0.05)).abs() < 1e-4,
            "{o:?}"
        );
        assert!(converged_at.unwrap() > 2000 && o.phase == EstimatorPhase::Converged);
    }

    #[test]
    fn the_washout_removes_a_constant_error_and_passes_a_growing_one() {
        // a constant 2 N internal force (grip squeeze) with a 0.3 N dead zone: without the washout it drives
        // the estimate; with it the estimate stays (after the washout's transient)
        let mut p = GraspEstimationParams::new(0.001, nominal());
        p.dead_zone_force = 0.3;
        p.estimate_position = false;
        p.washout_time_constant = 1.0;
        let twist = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
        let squeeze = Vector6::new(0.0, 2.0, 0.0, 0.0, 0.0, 0.0);
        let mut s = GraspEstimationState::new(&p);
        for _ in 0..10_000 {
            grasp_estimation_step(&p, &mut s, &twist, &squeeze);
        }
        let a0 = s.angle_from_nominal(&p);
        for _ in 0..10_000 {
            let o = grasp_estimation_step(&p, &mut s, &twist, &squeeze);
            assert!(o.in_dead_zone);
        }
        assert_eq!(s.angle_from_nominal(&p), a0);
        // a ramp (a drift) of 1 N/s passes as 1 N/s * tau_w = 1 N: outside the dead zone, the estimate moves
        let mut s2 = GraspEstimationState::new(&p);
        let mut moved = false;
        for k in 0..5_000 {
            let e = Vector6::new(0.0, 1e-3 * k as f64, 0.0, 0.0, 0.0, 0.0);
            let o = grasp_estimation_step(&p, &mut s2, &twist, &e);
            moved |= !o.in_dead_zone;
            if k == 4_999 {
                assert!((o.residual_force - 1.0).abs() < 0.1, "{o:?}");
            }
        }
        assert!(moved && s2.angle_from_nominal(&p) > 0.0);
        let mut q = p;
        q.washout_time_constant = 0.0;
        let mut s3 = GraspEstimationState::new(&q);
        for _ in 0..1_000 {
            grasp_estimation_step(&q, &mut s3, &twist, &squeeze);
        }
        assert!(
            s3.angle_from_nominal(&q) > 1e-3,
            "without the washout the squeeze turns the estimate"
        );
    }

    #[test]
    fn validate_names_the_parameter() {
        let mut p = GraspEstimationParams::new(0.001, nominal());
        assert!(p.validate().is_ok());
        p.gain_position = -1.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("gain_position"));
        p.gain_position = 1.0;
        p.max_angle = 4.0;
        assert!(p.validate().unwrap_err().to_string().contains("max_angle"));
    }
}

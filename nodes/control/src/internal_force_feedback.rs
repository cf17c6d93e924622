//! Internal-force feedback (issue 9, beyond the paper; section V names it as future work): integral
//! action on the internal wrench component (24) only, with the stiffness metric, so the object
//! impedance (27) seen by an external push is unchanged.
//!
//! # Law
//! With `f_int,i` the internal part of arm `i`'s wrench and `f_int,d,i` its target (zero, or the internal
//! part of a load distribution, [`crate::load_distribution`]), the reference of arm `i` gets the offset
//! `xi_i` (translation; rotation vector) integrated as
//!
//! `xi_dot_i = k_I K_i^-1 (f_int,i - f_int,d,i)`, clamped to `|xi_p| <= max_translation`,
//! `|xi_theta| <= max_rotation` (anti-windup: the state itself is clamped, so the integrator never
//! winds up beyond the limit and leaves it as soon as the error reverses).
//!
//! `K_i^-1 e` is the deflection the impedance (28) would need to yield the internal error `e`; the loop
//! moves the reference by that deflection with the time constant `1 / k_I` (quasi-static: with a rigid
//! grasp the internal deflection `d` obeys `d_dot = -k_I d` plus the kinematic drift it rejects). Sign: the
//! wrench is the load on the gripper (the object pushing it back, [`crate::object`]); moving the reference
//! in the direction of that load relieves it, the same direction the impedance yields.
//!
//! # Why an external push produces no correction (stiffness metric)
//! A push `w` on the rigid object displaces it by `delta x_o = K_o^-1 w` and loads the arms with
//! `f = K G^T delta x_o = G^+_K w` ([`crate::load_distribution`], module doc): in the metric
//! `W_i = K_i^o` this is exactly the external part, its internal part `(I - G^+_K G) f` is zero, so
//! `xi` does not move and the deflection under the push is the one without the loop. This also holds
//! during the transient when the arm impedances are proportional (`M_i = a K_i`, `D_i = b K_i`, e.g.
//! identical arms): `f = (a s^2 + b s + 1) K G^T delta x_o` stays in the range of `K G^T`. With the
//! paper's `G^dagger` (25) instead, a push torque would have an internal part and the loop would stiffen
//! the object.
//!
//! # Data path (the one place an arm reads the team)
//! Per cycle arm `i` needs its own wrench and the net object wrench `f_obj = G f = sum_j G_j h_j^o` (23)
//! (one 6-vector, or all arms' wrenches to compute it):
//! 1. its load `h_i` (base axes, at the end effector, object weight share **not** removed) to object
//!    axes: `h_i^o = R_bo^T h_i`, `R_bo = R_be eta_hat_i^-1` ([`rotate_wrench`]);
//! 2. `f_int,i^o = h_i^o - B^K_i f_obj` ([`crate::load_distribution::WeightedPseudoInverse::internal_of`],
//!    built once with [`crate::load_distribution::WeightedPseudoInverse::from_stiffness`]);
//! 3. the target `f_int,d,i^o` for the object weight `(m_o g^o; 0)`
//!    ([`crate::load_distribution::LoadDistribution::internal_target_of`]; zero for equal shares in the
//!    stiffness metric only when the grasp is symmetric, so always compute it);
//! 4. the error back to base axes (`R_bo e^o`) and [`internal_force_feedback_step`] with `K_i` in base
//!    axes; add `xi` to the reference pose and `xi_dot` to the reference twist (34).
//!
//! Per step: one 6x6 product, two clamps; nothing allocates.

use crate::errors::ControlError;
use crate::so3::{exp_quat, left_jacobian};
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

/// Parameters of the internal-force feedback of one arm (immutable during a cycle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalForceFeedbackParams {
    /// Sample time `Ts` (s).
    pub ts: f64,
    /// Integral gain `k_I` (1/s): the inverse time constant of the internal-force decay.
    pub gain: f64,
    /// Arm stiffness `K_i` (the impedance (28) stiffness, in the axes of the wrenches passed to the step).
    pub stiffness: Matrix6<f64>,
    /// Anti-windup clamp of the translational offset (m) and of the rotational offset (rad).
    pub max_translation: f64,
    pub max_rotation: f64,
    compliance: Matrix6<f64>,
}

impl InternalForceFeedbackParams {
    /// Validate and precompute `K_i^-1`. `stiffness` must be symmetric positive definite.
    pub fn new(
        ts: f64,
        gain: f64,
        stiffness: Matrix6<f64>,
        max_translation: f64,
        max_rotation: f64,
    ) -> Result<Self, ControlError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(ControlError::param(
                "internal_force_feedback.ts",
                format!("must be a positive sample time, got {ts}"),
            ));
        }
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(ControlError::param(
                "internal_force_feedback.gain",
                format!("must be finite and >= 0 (1/s), got {gain}"),
            ));
        }
        if gain * ts >= 1.0 {
            return Err(ControlError::param(
                "internal_force_feedback.gain",
                format!(
                    "gain * Ts = {} must be < 1 (the integrator would overshoot every sample)",
                    gain * ts
                ),
            ));
        }
        for (name, v) in [
            ("internal_force_feedback.max_translation", max_translation),
            ("internal_force_feedback.max_rotation", max_rotation),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::param(
                    name,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        if stiffness.iter().any(|x| !x.is_finite())
            || (stiffness - stiffness.transpose()).amax() > 1e-9 * (1.0 + stiffness.amax())
        {
            return Err(ControlError::param(
                "internal_force_feedback.stiffness",
                "must be finite and symmetric",
            ));
        }
        let compliance = stiffness
            .cholesky()
            .ok_or_else(|| {
                ControlError::param(
                    "internal_force_feedback.stiffness",
                    "must be positive definite (K^-1 maps the internal wrench to a deflection)",
                )
            })?
            .inverse();
        Ok(InternalForceFeedbackParams {
            ts,
            gain,
            stiffness,
            max_translation,
            max_rotation,
            compliance,
        })
    }

    /// `K_i^-1`.
    pub fn compliance(&self) -> &Matrix6<f64> {
        &self.compliance
    }
}

/// Mutable state: the integrated reference offset `xi = (xi_p; xi_theta)` and its rate over the last
/// step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InternalForceFeedbackState {
    pub offset: Vector6<f64>,
    /// `(xi(k+1) - xi(k)) / Ts` of the last step.
    pub rate: Vector6<f64>,
}

impl InternalForceFeedbackState {
    /// The wrench the impedance spring would produce for the current offset, `K_i xi`.
    pub fn wrench_equivalent(&self, p: &InternalForceFeedbackParams) -> Vector6<f64> {
        p.stiffness * self.offset
    }
    /// The internal wrench the feedback has relieved, `K_i xi + D_i xi_dot` (`D_i` the impedance (28)
    /// damping, same axes): add it to the internal wrench error fed to the grasp estimator
    /// ([`crate::grasp_estimation`], "With the internal-force feedback on").
    pub fn relieved_wrench(
        &self,
        p: &InternalForceFeedbackParams,
        damping: &Matrix6<f64>,
    ) -> Vector6<f64> {
        p.stiffness * self.offset + damping * self.rate
    }
    pub fn reset(&mut self) {
        self.offset = Vector6::zeros();
        self.rate = Vector6::zeros();
    }
}

/// Output of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalForceFeedbackOutput {
    /// Offset `xi(k)` as a pose: translation added to the reference position, rotation
    /// `exp(xi_theta)` pre-multiplying the reference orientation (same axes as the wrenches).
    pub offset: Isometry3<f64>,
    /// `xi_dot(k)` over `[k, k+1]` as a twist `(xi_p_dot; J_l(xi_theta) xi_theta_dot)`, to add to (34).
    pub twist: Vector6<f64>,
    /// `f_int,i - f_int,d,i` used (zero if the input was rejected).
    pub error: Vector6<f64>,
    /// The clamp limited the offset this step.
    pub saturated: bool,
    /// A non-finite input was replaced by zero error.
    pub input_rejected: bool,
}

/// One sample of the internal-force feedback: outputs `xi(k)` and its rate, advances to `xi(k+1)`.
/// `f_int` and `f_int_d` are this arm's internal wrench and its target, in the axes of
/// [`InternalForceFeedbackParams::stiffness`] (module doc, data path).
#[inline]
pub fn internal_force_feedback_step(
    p: &InternalForceFeedbackParams,
    s: &mut InternalForceFeedbackState,
    f_int: &Vector6<f64>,
    f_int_d: &Vector6<f64>,
) -> InternalForceFeedbackOutput {
    let mut e = f_int - f_int_d;
    let rejected = e.iter().any(|x| !x.is_finite());
    if rejected {
        e = Vector6::zeros();
    }
    let xi = s.offset;
    let mut next = xi + p.compliance * e * (p.gain * p.ts);
    let mut saturated = false;
    let lin = Vector3::new(next[0], next[1], next[2]);
    let nl = lin.norm();
    if nl > p.max_translation {
        let k = if nl > 0.0 {
            p.max_translation / nl
        } else {
            0.0
        };
        next[0] *= k;
        next[1] *= k;
        next[2] *= k;
        saturated = true;
    }
    let ang = Vector3::new(next[3], next[4], next[5]);
    let na = ang.norm();
    if na > p.max_rotation {
        let k = if na > 0.0 { p.max_rotation / na } else { 0.0 };
        next[3] *= k;
        next[4] *= k;
        next[5] *= k;
        saturated = true;
    }
    let rate = (next - xi) / p.ts;
    let th = Vector3::new(xi[3], xi[4], xi[5]);
    let w = left_jacobian(&th) * Vector3::new(rate[3], rate[4], rate[5]);
    s.offset = next;
    s.rate = rate;
    InternalForceFeedbackOutput {
        offset: Isometry3::from_parts(Translation3::new(xi[0], xi[1], xi[2]), exp_quat(&th)),
        twist: Vector6::new(rate[0], rate[1], rate[2], w.x, w.y, w.z),
        error: e,
        saturated,
        input_rejected: rejected,
    }
}

/// Re-express a wrench (or twist) `(f; tau)` in other axes: `(R f; R tau)` (same reference point).
#[inline]
pub fn rotate_wrench(r: &UnitQuaternion<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    let f = r * Vector3::new(w[0], w[1], w[2]);
    let t = r * Vector3::new(w[3], w[4], w[5]);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impedance::ImpedanceGains;

    fn params(gain: f64) -> InternalForceFeedbackParams {
        InternalForceFeedbackParams::new(0.001, gain, ImpedanceGains::paper().k, 0.05, 0.1).unwrap()
    }

    #[test]
    fn constant_error_integrates_linearly_through_the_compliance() {
        let p = params(2.0);
        let mut s = InternalForceFeedbackState::default();
        let e = Vector6::new(4.0, 0.0, -2.0, 0.0, 0.0, 0.1);
        let zero = Vector6::zeros();
        let mut last = None;
        for _ in 0..1000 {
            last = Some(internal_force_feedback_step(&p, &mut s, &e, &zero));
        }
        // xi(1 s) = k_I K^-1 e * 1 s = 2 * (4/200, 0, -2/200, 0, 0, 0.1/10)
        let expect = Vector6::new(0.04, 0.0, -0.02, 0.0, 0.0, 0.02);
        assert!((s.offset - expect).norm() < 1e-12, "{}", s.offset);
        let out = last.unwrap();
        assert!((out.twist - expect).norm() < 1e-6, "{}", out.twist);
        assert!(!out.saturated);
        // the target is subtracted
        let mut s2 = InternalForceFeedbackState::default();
        internal_force_feedback_step(&p, &mut s2, &e, &e);
        assert_eq!(s2.offset, Vector6::zeros());
    }

    #[test]
    fn anti_windup_clamps_and_recovers_at_once() {
        let p = params(5.0);
        let mut s = InternalForceFeedbackState::default();
        let e = Vector6::new(100.0, 0.0, 0.0, 0.0, 0.0, 20.0);
        let zero = Vector6::zeros();
        let mut sat = false;
        for _ in 0..5000 {
            sat |= internal_force_feedback_step(&p, &mut s, &e, &zero).saturated;
        }
        assert!(sat);
        assert!((s.offset.fixed_rows::<3>(0).norm() - 0.05).abs() < 1e-12);
        assert!((s.offset.fixed_rows::<3>(3).norm() - 0.1).abs() < 1e-12);
        // reversing the error leaves the limit on the very next step (no wound-up integral)
        let out = internal_force_feedback_step(&p, &mut s, &(-e), &zero);
        assert!(!out.saturated);
        assert!(s.offset[0] < 0.05 && out.twist[0] < 0.0);
    }

    #[test]
    fn closed_loop_quasi_static_decay_has_time_constant_one_over_gain() {
        // rigid grasp, quasi-static: internal wrench f = K (b - xi) for a constant bias deflection b
        let p = params(1.0);
        let mut s = InternalForceFeedbackState::default();
        let b = Vector6::new(0.02, -0.01, 0.0, 0.0, 0.0, 0.03);
        let k = ImpedanceGains::paper().k;
        for _ in 0..1000 {
            let f = k * (b - s.offset);
            internal_force_feedback_step(&p, &mut s, &f, &Vector6::zeros());
        }
        // discrete: (1 - k_I Ts)^1000 of the bias remains
        let remain = (1.0f64 - 0.001).powi(1000);
        assert!(((b - s.offset).norm() / b.norm() - remain).abs() < 1e-9);
        assert!((remain - (-1.0f64).exp()).abs() < 1e-3);
    }

    #[test]
    fn refuses_bad_parameters_and_rejects_nan() {
        let k = ImpedanceGains::paper().k;
        assert!(InternalForceFeedbackParams::new(0.001, -1.0, k, 0.1, 0.1).is_err());
        assert!(InternalForceFeedbackParams::new(0.001, 2000.0, k, 0.1, 0.1).is_err());
        assert!(InternalForceFeedbackParams::new(0.0, 1.0, k, 0.1, 0.1).is_err());
        assert!(InternalForceFeedbackParams::new(0.001, 1.0, k, f64::NAN, 0.1).is_err());
        let mut sing = k;
        sing[(5, 5)] = 0.0;
        let e = InternalForceFeedbackParams::new(0.001, 1.0, sing, 0.1, 0.1).unwrap_err();
        assert!(e.to_string().contains("positive definite"), "{e}");
        let p = params(1.0);
        let mut s = InternalForceFeedbackState::default();
        let mut bad = Vector6::zeros();
        bad[2] = f64::NAN;
        let out = internal_force_feedback_step(&p, &mut s, &bad, &Vector6::zeros());
        assert!(out.input_rejected && s.offset == Vector6::zeros());
    }

    #[test]
    fn an_external_push_produces_no_correction() {
        use crate::load_distribution::WeightedPseudoInverse;
        use crate::object::GraspMatrix;
        let g = GraspMatrix::new([
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ]);
        let k = ImpedanceGains::paper().k;
        let split = WeightedPseudoInverse::from_stiffness(g, &[k; 4]).unwrap();
        let paper = crate::load_distribution::LoadDistribution::equal(g).unwrap();
        let p = params(5.0);
        // a 20 N push and a 30 N m push as the arms take them through their impedances: G^+_K w
        for w in [
            Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 30.0),
        ] {
            let f = split.distribute(&w);
            let f_obj = g.object_wrench(&f);
            for i in 0..4 {
                let mut s = InternalForceFeedbackState::default();
                let f_int = split.internal_of(i, &f[i], &f_obj);
                for _ in 0..1000 {
                    internal_force_feedback_step(&p, &mut s, &f_int, &Vector6::zeros());
                }
                assert!(s.offset.norm() < 1e-12, "arm {i}: {}", s.offset);
                // the paper's metric (25) would see an internal part of the torque push and correct it
                let int_paper = f[i] - paper.inverse.share(i, &f_obj);
                if w[5] != 0.0 {
                    assert!(int_paper.norm() > 1.0, "arm {i}: {int_paper}");
                }
            }
        }
    }

    #[test]
    fn rotate_wrench_is_blockwise_rotation() {
        let r = UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0);
        let w = Vector6::new(1.0, 2.0, 3.0, -1.0, 0.5, 0.2);
        let m = crate::grasp::block_diag_rot(&r.to_rotation_matrix().into_inner());
        assert!((rotate_wrench(&r, &w) - m * w).norm() < 1e-14);
    }
}

//! Issue 9 options of the arm node (all off by default: with none enabled the node computes exactly
//! what it computed before, bit for bit): internal-force feedback, online grasp estimation, a load
//! share, and the data path they need. This module holds the options as configured ([`Options`], read
//! and validated from the parameters that `crate::params::declare` declares) and their per-step maths
//! ([`Options::step`], [`OptionsState`]); `crate::options_runtime` holds their topics and the team
//! input of each step (`OptionsRuntime`).
//!
//! # Data path: `/object/internal_wrench` (explicit, optional)
//! The internal wrench (24) needs every arm's wrench. An arm subscribes to
//! `/object/internal_wrench` (internal_wrench_node) only when `internal_force_feedback.enabled` or
//! `grasp_estimation.enabled` is set, and takes from it one 6-vector: the net object wrench
//! `f_obj = sum_j G_j h_j^o` (23) of the **previous** step, from the per-arm `measured` entries (object
//! axes, at each grasp point) and the team's grasp points `team.rho`. Its own wrench it takes fresh
//! from its own sensor with its own (estimated) grasp. Chosen over subscribing to the other arms'
//! `/{arm}/wrench` because those are in each arm's sensor frame: turning them into object axes would need
//! every other arm's joint state, URDF and grasp in every arm node; the internal_wrench_node already
//! does exactly that once, for everybody. Using step `k-1` keeps it off the critical path (like the
//! platform compensation (33)): the internal_wrench_node computes `k-1` while the arms compute `k-1`.
//! In lockstep the arm waits for `internal_wrench(k-1)`; if it has not come 50 ms (wall) after every
//! other input of the step, the newest one is used and counted (a lost sample must not hang the team).
//!
//! # Per step (after `arm_step(k)`, which gives the end-effector wrench `h_i` in base axes)
//! 1. `R_bo = R_be eta_hat^-1`, `h_i^o = R_bo^T h_i`, `g^o = R_bo^T g`;
//! 2. `f_int,i^o = h_i^o - B^K_i f_obj` (stiffness metric: `coop_control::load_distribution`,
//!    `B^K_i` built at start from `team.rho` and this arm's stiffness, assumed the same for every arm);
//! 3. target `f_int,d,i^o = c_i G_i^-1 w_g - B^K_i w_g` with `w_g = (m_o g^o; 0)`: the internal part of
//!    the load distribution (shares `load_share`, equal by default), so the feedback keeps the shares;
//! 4. grasp estimation (`coop_control::grasp_estimation`) with the commanded object twist of step `k`
//!    and the error `e^o = f_int,i^o - f_int,d,i^o` (plus, with the feedback on, the wrench it has
//!    relieved, `R_bo^T (K_i xi + D_i xi_dot)`); the new estimate is used by (5) and the gravity
//!    compensation from step `k+1`, and published on `/{arm}/grasp_estimate` every
//!    `grasp_estimation.publish_every` steps;
//! 5. internal-force feedback (`coop_control::internal_force_feedback`) with `R_bo e^o` and `K_i` (base
//!    axes): the change of its offset `xi` moves the suspension point `x_i,d(k+1)` (the reference (34)
//!    follows through the CLIK).
//!
//! The estimator's state ([`coop_control::grasp_estimation::EstimatorPhase`] and the resolution the
//! recent motion gives) is in the arm's 1 Hz `/diagnostics` (`grasp_estimation phase`,
//! `grasp_estimation resolution`); the `converged` flag of `/{arm}/grasp_estimate` needs excitation
//! (the motion must resolve every estimated parameter to `converged_tolerance_*`), not only a still
//! estimate.
//!
//! # Common mode: the team's reference arm
//! All grasps rotated or shifted together produce no internal wrench. With every arm estimating, the
//! estimates drift together and diverge (measured on the 5 m transport with a 5 deg bias on arm 4, every
//! arm estimating: every estimate drifts to 8.2-8.3 deg, object path error 68 cm with the washout configuration,
//! 29 cm with the former 2.5 N dead zone). `grasp_estimation.reference_arm_id` names the team's frozen arm
//! on every arm: an estimating arm without it logs a warning with this reason at start; the named arm
//! must have `reference_arm: true` (else exit 2).
//!
//! The load share alone needs no data path: the gravity compensation of `arm_step` removes
//! `(1/N) G_i^-1 (m g; 0)`, which is linear in `m`, so a share `c_i` is the mass `c_i N m_o` there.

use coop_control::grasp::GraspGeometry;
use coop_control::grasp_estimation::{
    grasp_estimation_step, GraspEstimationOutput, GraspEstimationParams, GraspEstimationState,
};
use coop_control::internal_force_feedback::{
    internal_force_feedback_step, rotate_wrench, InternalForceFeedbackParams,
    InternalForceFeedbackState,
};
use coop_control::load_distribution::gravity_load_share;
use coop_control::team::{normalised_shares, object_wrench, TeamModel};
use nalgebra::{Isometry3, Matrix6, UnitQuaternion, Vector3, Vector6};

use crate::params::{Params, Tunables};

/// The validated options of one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// 0-based index of this arm in the team.
    pub index: usize,
    pub n_arms: usize,
    /// Normalised share `c_i` of this arm (`1/N` without `load_share`).
    pub share: f64,
    /// `load_share` was given.
    pub shares_given: bool,
    pub feedback: Option<InternalForceFeedbackParams>,
    pub estimation: Option<GraspEstimationParams>,
    pub publish_every: u64,
    /// Why this configuration may let the estimates drift together (logged at start).
    pub common_mode_warning: Option<String>,
    /// Team grasp points (object frame), one per arm (empty when no option needs them).
    pub team_rho: Vec<Vector3<f64>>,
    /// `B^K_i` of the stiffness-metric pseudo-inverse (object axes).
    pub split_block: Matrix6<f64>,
    /// Impedance damping `D_i` (base axes): the feedback's relieved wrench `K xi + D xi_dot`.
    pub damping: Matrix6<f64>,
}

/// Mutable state of the options.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OptionsState {
    pub feedback: InternalForceFeedbackState,
    pub estimation: Option<GraspEstimationState>,
    /// Last output of the estimator (for publishing).
    pub last_estimate: Option<GraspEstimationOutput>,
    /// Internal wrench error `f_int,i^o - f_int,d,i^o` of the last step (object axes).
    pub last_error: Vector6<f64>,
}

impl Options {
    /// True if an option needs the team's wrenches.
    pub fn needs_team(&self) -> bool {
        self.feedback.is_some() || self.estimation.is_some()
    }

    /// Reads and validates the options. `Err((parameter, reason))`.
    pub fn from_params(s: &Params, t: &Tunables, ts: f64) -> Result<Options, (String, String)> {
        let bad = |p: &str, r: String| (p.to_string(), r);
        let arm_id = s.arm_id;
        let n = t.n_arms;
        let index = (arm_id - 1).max(0) as usize;
        if index >= n {
            return Err(bad(
                "arm_id",
                format!("arm_id {arm_id} is outside the team of n_arms = {n}"),
            ));
        }
        let shares = &s.load_share;
        let shares_given = !shares.is_empty();
        let share = if shares_given {
            if shares.len() != n {
                return Err(bad(
                    "load_share",
                    format!(
                        "needs one share per arm (n_arms = {n}), got {}",
                        shares.len()
                    ),
                ));
            }
            let mut c = vec![0.0; n];
            normalised_shares(shares, &mut c).map_err(|e| bad("load_share", e.to_string()))?;
            c[index]
        } else {
            1.0 / n as f64
        };
        let fb_on = s.internal_force_feedback.enabled;
        let est_on = s.grasp_estimation.enabled;
        let mut team_rho = Vec::new();
        let mut split_block = Matrix6::zeros();
        if fb_on || est_on {
            let rho = &s.team.rho;
            if rho.len() != 3 * n || rho.iter().any(|x| !x.is_finite()) {
                return Err(bad("team.rho", format!("internal_force_feedback / grasp_estimation need the team's grasp points: 3 x n_arms = {} finite values, got {}", 3 * n, rho.len())));
            }
            team_rho = (0..n)
                .map(|j| Vector3::new(rho[3 * j], rho[3 * j + 1], rho[3 * j + 2]))
                .collect();
            let k = t.impedance.gains.k;
            let d = k.diagonal();
            let iso =
                |a: usize| (d[a + 1] - d[a]).abs() + (d[a + 2] - d[a]).abs() <= 1e-9 * d[a].abs();
            if !(iso(0) && iso(3)) || (k - Matrix6::from_diagonal(&d)).amax() > 0.0 {
                return Err(bad("impedance.stiffness", format!("internal_force_feedback / grasp_estimation use the stiffness metric with K_i^o = K_i, which needs equal translational and equal rotational stiffnesses; got {:?}", d.as_slice())));
            }
            // B^K_i of the stiffness-metric pseudo-inverse, equal stiffnesses K_i^o = K_i
            split_block = TeamModel::from_stiffness(&team_rho, &vec![k; n])
                .map(|m| m.block(index))
                .map_err(|e| bad("team.rho", e.to_string()))?;
        }
        let feedback = if fb_on {
            Some(
                InternalForceFeedbackParams::new(
                    ts,
                    s.internal_force_feedback.gain,
                    t.impedance.gains.k,
                    s.internal_force_feedback.max_translation,
                    s.internal_force_feedback.max_rotation,
                )
                .map_err(|e| bad("internal_force_feedback", e.to_string()))?,
            )
        } else {
            None
        };
        // the team's reference arm (0: not named), read once for the check and the warning
        let rid = s.grasp_estimation.reference_arm_id;
        let estimation = if est_on {
            let mut p = GraspEstimationParams::new(ts, t.grasp);
            p.estimate_orientation = s.grasp_estimation.orientation;
            p.estimate_position = s.grasp_estimation.position;
            p.gain_orientation = s.grasp_estimation.gain_orientation;
            p.gain_position = s.grasp_estimation.gain_position;
            p.dead_zone_force = s.grasp_estimation.dead_zone_force;
            p.dead_zone_torque = s.grasp_estimation.dead_zone_torque;
            p.max_angle = s.grasp_estimation.max_angle.to_radians();
            p.max_distance = s.grasp_estimation.max_distance;
            p.reference_arm = s.grasp_estimation.reference_arm;
            p.converged_time = s.grasp_estimation.converged_time;
            p.washout_time_constant = s.grasp_estimation.washout_time_constant;
            p.converged_tolerance_orientation = s
                .grasp_estimation
                .converged_tolerance_orientation
                .to_radians();
            p.converged_tolerance_position = s.grasp_estimation.converged_tolerance_position;
            // the stiffness that turns a grasp drift into internal force: this arm's translational one
            p.stiffness = t.impedance.gains.k[(0, 0)];
            p.validate()
                .map_err(|e| bad("grasp_estimation", e.to_string()))?;
            if rid < 0 || rid as usize > n {
                return Err(bad(
                    "grasp_estimation.reference_arm_id",
                    format!("must be an arm_id of the team (1..={n}) or 0, got {rid}"),
                ));
            }
            if rid == arm_id && !p.reference_arm {
                return Err(bad(
                    "grasp_estimation.reference_arm",
                    format!(
                        "is false but grasp_estimation.reference_arm_id names this arm ({arm_id}) as \
                         the team's reference: the named arm must be frozen \
                         (grasp_estimation.reference_arm: true)"
                    ),
                ));
            }
            Some(p)
        } else {
            None
        };
        let common_mode_warning = match &estimation {
            Some(p) if !p.reference_arm && rid == 0 => Some(
                "grasp_estimation: no team reference arm named (grasp_estimation.reference_arm_id = 0). \
                 All grasps rotated or shifted together produce no internal wrench: if every arm estimates, \
                 the estimates drift together and diverge (measured on the 5 m transport with a 5 deg bias: \
                 every estimate drifts to 8.2-8.3 deg, object path error 68 cm). Freeze one arm \
                 (grasp_estimation.reference_arm: true) and name it on every arm \
                 (grasp_estimation.reference_arm_id)."
                    .to_string(),
            ),
            _ => None,
        };
        Ok(Options {
            common_mode_warning,
            index,
            n_arms: n,
            share,
            shares_given,
            feedback,
            estimation,
            publish_every: s.grasp_estimation.publish_every.max(1) as u64,
            team_rho,
            split_block,
            damping: t.impedance.gains.d,
        })
    }

    /// The mass `arm_step`'s equal-share gravity compensation must use for this arm's share:
    /// `c_i N m_o` (the object mass itself without `load_share`, bit for bit).
    pub fn compensation_mass(&self, object_mass: f64) -> f64 {
        if self.shares_given {
            self.share * self.n_arms as f64 * object_mass
        } else {
            object_mass
        }
    }

    /// Initial state.
    pub fn state(&self) -> OptionsState {
        OptionsState {
            estimation: self.estimation.as_ref().map(GraspEstimationState::new),
            ..Default::default()
        }
    }

    /// Net object wrench `f_obj = sum_j G_j h_j^o` (23) from the per-arm object-frame wrenches at their
    /// grasp points (the `measured` entries of `/object/internal_wrench`, arm_id order).
    pub fn object_wrench(&self, measured: &[Vector6<f64>]) -> Vector6<f64> {
        object_wrench(&self.team_rho, measured)
    }

    /// One step of the options after `arm_step(k)` (module doc): updates the grasp estimate in
    /// `grasp` and shifts the suspension point `x_d` by the feedback's change of offset.
    /// `wrench_ee`: this arm's end-effector wrench of step `k` (base axes, load on the gripper);
    /// `ee_rotation`: measured `R_be(k)`; `object_twist`: commanded object body twist of step `k`;
    /// `f_obj`: net object wrench (of step `k-1`); `object_mass` the real `m_o`; `gravity_base` `g`.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        st: &mut OptionsState,
        grasp: &mut GraspGeometry,
        x_d: &mut Isometry3<f64>,
        wrench_ee: &Vector6<f64>,
        ee_rotation: &UnitQuaternion<f64>,
        object_twist: &Vector6<f64>,
        f_obj: &Vector6<f64>,
        object_mass: f64,
        gravity_base: &Vector3<f64>,
    ) {
        let r_bo = ee_rotation * grasp.eta.inverse();
        let r_ob = r_bo.inverse();
        let h_o = rotate_wrench(&r_ob, wrench_ee);
        let g_o = r_ob * gravity_base;
        let f_int = h_o - self.split_block * f_obj;
        let w_g = g_o * object_mass;
        let w_g = Vector6::new(w_g.x, w_g.y, w_g.z, 0.0, 0.0, 0.0);
        let target =
            gravity_load_share(self.share, &grasp.rho, object_mass, &g_o) - self.split_block * w_g;
        let e_o = f_int - target;
        st.last_error = e_o;
        if let (Some(p), Some(s)) = (&self.estimation, st.estimation.as_mut()) {
            // with the feedback on, what it has already relieved is part of the grasp error
            // (coop_control::grasp_estimation, "With the internal-force feedback on")
            let e_est = match &self.feedback {
                Some(f) => {
                    e_o + rotate_wrench(&r_ob, &st.feedback.relieved_wrench(f, &self.damping))
                }
                None => e_o,
            };
            let out = grasp_estimation_step(p, s, object_twist, &e_est);
            *grasp = out.estimate;
            st.last_estimate = Some(out);
        }
        if let Some(p) = &self.feedback {
            let before = st.feedback.offset;
            internal_force_feedback_step(
                p,
                &mut st.feedback,
                &rotate_wrench(&r_bo, &e_o),
                &Vector6::zeros(),
            );
            let d = st.feedback.offset - before;
            x_d.translation.vector += Vector3::new(d[0], d[1], d[2]);
            let rot_before =
                UnitQuaternion::from_scaled_axis(Vector3::new(before[3], before[4], before[5]));
            let o = st.feedback.offset;
            let rot_after = UnitQuaternion::from_scaled_axis(Vector3::new(o[3], o[4], o[5]));
            x_d.rotation = rot_after * rot_before.inverse() * x_d.rotation;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coop_control::impedance::ImpedanceGains;
    use coop_control::load_distribution::{LoadDistribution, WeightedPseudoInverse};
    use coop_control::object::GraspMatrix;

    fn paper_rho() -> [Vector3<f64>; 4] {
        [
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ]
    }

    fn options(index: usize, shares: Option<[f64; 4]>, fb: bool) -> Options {
        let k = ImpedanceGains::paper().k;
        let rho = paper_rho();
        let team_rho = rho.to_vec();
        let split = TeamModel::from_stiffness(&rho, &[k; 4]).unwrap();
        let (share, given) = match shares {
            Some(c) => (c[index] / c.iter().sum::<f64>(), true),
            None => (0.25, false),
        };
        Options {
            index,
            n_arms: 4,
            share,
            shares_given: given,
            feedback: fb
                .then(|| InternalForceFeedbackParams::new(0.001, 2.0, k, 0.05, 0.1).unwrap()),
            estimation: None,
            publish_every: 10,
            common_mode_warning: None,
            team_rho,
            split_block: split.block(index),
            damping: ImpedanceGains::paper().d,
        }
    }

    #[test]
    fn the_load_share_is_the_compensation_mass_and_nothing_without_it() {
        let o = options(0, Some([0.3, 0.2, 0.2, 0.3]), false);
        assert!((o.compensation_mass(10.2) - 0.3 * 4.0 * 10.2).abs() < 1e-12);
        let plain = options(0, None, false);
        assert_eq!(plain.compensation_mass(3.2).to_bits(), 3.2f64.to_bits());
    }

    #[test]
    fn the_shared_load_gives_no_error_and_a_push_moves_nothing() {
        // object axes = base axes (identity end-effector and grasp orientation) for the check
        let shares = [0.3, 0.2, 0.2, 0.3];
        let rho = paper_rho();
        let g = Vector3::new(0.0, 0.0, -9.81);
        let m = 10.2;
        let dist = LoadDistribution::<4>::new(GraspMatrix::new(rho), &shares).unwrap();
        let w_g = Vector6::new(0.0, 0.0, -9.81 * m, 0.0, 0.0, 0.0);
        let h: [Vector6<f64>; 4] = dist.desired_wrenches(&w_g);
        let k = ImpedanceGains::paper().k;
        let split =
            WeightedPseudoInverse::<4>::from_stiffness(GraspMatrix::new(rho), &[k; 4]).unwrap();
        for i in 0..4 {
            let o = options(i, Some(shares), true);
            let mut st = o.state();
            let f_obj = o.object_wrench(&h);
            assert!((f_obj - w_g).norm() < 1e-9);
            let mut grasp = GraspGeometry::new(rho[i], UnitQuaternion::identity());
            let mut x_d = Isometry3::identity();
            o.step(
                &mut st,
                &mut grasp,
                &mut x_d,
                &h[i],
                &UnitQuaternion::identity(),
                &Vector6::zeros(),
                &f_obj,
                m,
                &g,
            );
            assert!(
                st.last_error.norm() < 1e-9,
                "arm {i}: shares are the target: {}",
                st.last_error
            );
            assert!(x_d.translation.vector.norm() < 1e-12);
            // a push distributed through the stiffnesses (what a rigid object does) adds no error
            let push = Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 30.0);
            let extra = split.distribute(&push);
            let hp: [Vector6<f64>; 4] = core::array::from_fn(|j| h[j] + extra[j]);
            let f_obj = o.object_wrench(&hp);
            o.step(
                &mut st,
                &mut grasp,
                &mut x_d,
                &hp[i],
                &UnitQuaternion::identity(),
                &Vector6::zeros(),
                &f_obj,
                m,
                &g,
            );
            assert!(
                st.last_error.norm() < 1e-9,
                "arm {i}: push: {}",
                st.last_error
            );
            assert!(x_d.translation.vector.norm() < 1e-12);
        }
        // equal shares as the target would see the 30/20/20/30 load as internal: the feedback moves
        let o = options(0, None, true);
        let mut st = o.state();
        let mut grasp = GraspGeometry::new(rho[0], UnitQuaternion::identity());
        let mut x_d = Isometry3::identity();
        o.step(
            &mut st,
            &mut grasp,
            &mut x_d,
            &h[0],
            &UnitQuaternion::identity(),
            &Vector6::zeros(),
            &o.object_wrench(&h),
            m,
            &g,
        );
        assert!(st.last_error.norm() > 1.0, "{}", st.last_error);
        // arm 1 carries more than an equal share (load on the gripper: -z); the reference yields down
        assert!(st.last_error[2] < 0.0 && x_d.translation.z < 0.0);
    }

    /// The schema's defaults with arm `arm_id` estimating its grasp orientation (washout 10 s).
    fn map(arm_id: i64, reference_arm: bool, reference_arm_id: i64) -> Params {
        let mut p = Params {
            arm_id,
            ..Params::default()
        };
        p.grasp.eta = vec![1.0, 0.0, 0.0, 0.0];
        p.team.rho = paper_rho().iter().flat_map(|r| [r.x, r.y, r.z]).collect();
        let e = &mut p.grasp_estimation;
        e.enabled = true;
        e.orientation = true;
        e.position = false;
        e.reference_arm = reference_arm;
        e.reference_arm_id = reference_arm_id;
        e.washout_time_constant = 10.0;
        p
    }

    #[test]
    fn the_team_reference_arm_is_checked_and_its_absence_warned() {
        let opts = |arm_id, reference, id| {
            let m = map(arm_id, reference, id);
            let t = crate::params::validate(&m).unwrap();
            Options::from_params(&m, &t, 0.001)
        };
        // arm 4 estimating, arm 1 named as the reference: no warning; the washout and tolerances read
        let o = opts(4, false, 1).unwrap();
        let p = o.estimation.unwrap();
        assert!(o.common_mode_warning.is_none());
        assert_eq!(p.washout_time_constant, 10.0);
        assert!((p.converged_tolerance_orientation - 0.5f64.to_radians()).abs() < 1e-15);
        assert_eq!(p.stiffness, 200.0);
        // arm 1, the named reference, frozen: fine
        assert!(opts(1, true, 1).unwrap().common_mode_warning.is_none());
        // no reference named and this arm estimating: the reason is given
        let w = opts(4, false, 0).unwrap().common_mode_warning.unwrap();
        assert!(
            w.contains("diverge") && w.contains("reference_arm_id"),
            "{w}"
        );
        // other arms may be frozen too (the scenarios estimate arm 4 only)
        assert!(opts(3, true, 1).unwrap().common_mode_warning.is_none());
        // inconsistent: arm 1 named but not frozen; an id outside the team
        let (param, why) = opts(1, false, 1).unwrap_err();
        assert_eq!(param, "grasp_estimation.reference_arm");
        assert!(why.contains("names this arm (1)"), "{why}");
        let (param, _) = opts(4, false, 5).unwrap_err();
        assert_eq!(param, "grasp_estimation.reference_arm_id");
    }
}

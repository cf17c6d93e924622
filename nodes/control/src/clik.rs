//! Closed-loop damped-least-squares inverse kinematics (15) for a redundant arm:
//! `qdot_r = J^#(xdot_r + K_p e) + (I - J^# J) qdot_0`, `q_r(t) = q_r(0) + int qdot_r`, with
//!
//! - **adaptive damping** (Nakamura / Maciejewski-Klein): `J^# = J^T (J J^T + lambda^2 I)^-1` with
//!   `lambda^2 = lambda_max^2 (1 - (sigma_min / epsilon)^2)` when the smallest singular value
//!   `sigma_min < epsilon`, else 0. `sigma_min` is the square root of the smallest eigenvalue of the
//!   6x6 `J J^T`, estimated by shifted inverse iteration warm-started from the previous cycle's
//!   eigenvector (3 iterations a cycle; accurate where damping switches on, checked against the exact
//!   eigen-decomposition in the tests); the damped system is solved by a fixed-size Cholesky
//!   factorisation (no allocation, no SVD).
//! - **redundancy resolution** in the null space: `qdot_0 = k_jl grad H(q) + k_post (q_rest - q)` with the
//!   joint-range criterion `H(q) = -1/(2N) sum ((q_j - qbar_j) / (q_max,j - q_min,j))^2` (Liegeois).
//! - **joint position and velocity limits inside the solution** (saturation in the null space, SNS-style,
//!   Flacco et al. 2012): per sample the admissible joint velocity box is
//!   `max(-v_max, (q_min - q)/Ts) <= qdot <= min(v_max, (q_max - q)/Ts)`; the most violating joint is
//!   frozen at its bound, removed from the Jacobian, and the task is re-solved with the remaining joints,
//!   until the solution is admissible. Only if the task cannot be met with the remaining joints is the
//!   result clipped to the box (the task is then not fully achieved; reported in `ClikOutput::saturated`).
//! - the joint reference `(q_r, qdot_r, qddot_r)`: `q_r` integrated (explicit Euler, `q_r+ = q_r + Ts qdot_r`,
//!   within limits by construction), `qddot_r` the finite difference of `qdot_r`, optionally first-order
//!   low-pass filtered.
//!
//! The kinematics are evaluated at the reference `q_r` (classical CLIK: the loop is closed on the
//! kinematic reference; the computed-torque controller (12)-(13) makes `q ~ q_r`).
//! Orientation error: rotation vector `log(R_r R(q_r)^T)` (base axes).

use crate::errors::ControlError;
use crate::kinematics::{ArmKinematics, JointLimits};
use nalgebra::{Isometry3, Matrix6, SMatrix, SVector, Vector3, Vector6};

/// CLIK parameters (immutable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikParams<const N: usize> {
    /// Sample time `Ts` (s).
    pub ts: f64,
    /// Task-space error gain `K_p` (1/s), diagonal `(linear; angular)`. Discrete loop stable for `K_p Ts < 2`.
    pub kp: Vector6<f64>,
    /// Maximum damping `lambda_max`.
    pub damping_max: f64,
    /// Singular-value threshold `epsilon` below which damping is switched on.
    pub sigma_threshold: f64,
    /// Gain of the joint-range gradient in the null space.
    pub k_joint_limit: f64,
    /// Gain of the posture term `q_rest - q` in the null space (1/s).
    pub k_posture: f64,
    /// Rest posture for the posture term.
    pub q_rest: SVector<f64, N>,
    /// Joint limits (positions with a safety margin already applied by the caller, velocities).
    pub limits: JointLimits<N>,
    /// Time constant of the first-order filter on `qddot_r` (s); 0 = raw finite difference.
    pub accel_filter_tau: f64,
    /// Clamp on the task error used in the loop: `(linear m, angular rad)`.
    pub max_error: (f64, f64),
}

impl<const N: usize> ClikParams<N> {
    /// Defaults for a 1 kHz loop: `K_p = 50/s`, `lambda_max = 0.05`, `epsilon = 0.05`,
    /// small joint-limit gradient, no posture term, raw finite-difference accelerations.
    pub fn new(ts: f64, limits: JointLimits<N>) -> Self {
        ClikParams {
            ts,
            kp: Vector6::repeat(50.0),
            damping_max: 0.05,
            sigma_threshold: 0.05,
            k_joint_limit: 0.5,
            k_posture: 0.0,
            q_rest: (limits.lower + limits.upper) * 0.5,
            limits,
            accel_filter_tau: 0.0,
            max_error: (0.05, 0.2),
        }
    }
    /// Validate the parameters.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(ControlError::param(
                "ts",
                format!("must be positive, got {}", self.ts),
            ));
        }
        if self
            .kp
            .iter()
            .any(|k| !(k.is_finite() && *k >= 0.0 && k * self.ts < 2.0))
        {
            return Err(ControlError::param(
                "kp",
                format!(
                    "each gain must be in [0, 2/Ts) = [0, {}), got {:?}",
                    2.0 / self.ts,
                    self.kp.as_slice()
                ),
            ));
        }
        if !(self.damping_max >= 0.0 && self.sigma_threshold > 0.0) {
            return Err(ControlError::param(
                "damping",
                "damping_max must be >= 0 and sigma_threshold > 0",
            ));
        }
        for j in 0..N {
            if !matches!(
                self.limits.lower[j].partial_cmp(&self.limits.upper[j]),
                Some(std::cmp::Ordering::Less)
            ) {
                return Err(ControlError::param(
                    "limits",
                    format!(
                        "joint {j}: lower {} >= upper {}",
                        self.limits.lower[j], self.limits.upper[j]
                    ),
                ));
            }
            if !matches!(
                self.limits.velocity[j].partial_cmp(&0.0),
                Some(std::cmp::Ordering::Greater)
            ) {
                return Err(ControlError::param(
                    "limits",
                    format!("joint {j}: velocity limit must be > 0"),
                ));
            }
        }
        Ok(())
    }
}

/// CLIK state (mutable): the joint reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikState<const N: usize> {
    pub q_r: SVector<f64, N>,
    pub q_r_dot: SVector<f64, N>,
    pub q_r_ddot: SVector<f64, N>,
    /// Warm start of the inverse iteration estimating the direction of the smallest singular value.
    pub sigma_dir: Vector6<f64>,
}

impl<const N: usize> ClikState<N> {
    /// Start at `q_r(0) = q0` at rest.
    pub fn new(q0: SVector<f64, N>) -> Self {
        ClikState {
            q_r: q0,
            q_r_dot: SVector::zeros(),
            q_r_ddot: SVector::zeros(),
            sigma_dir: Vector6::repeat(1.0 / 6f64.sqrt()),
        }
    }
}

/// Output of one CLIK step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikOutput<const N: usize> {
    /// `q_r` after the step (the position reference for the next sample).
    pub q_r: SVector<f64, N>,
    /// `qdot_r` applied over the step.
    pub q_r_dot: SVector<f64, N>,
    /// `qddot_r`.
    pub q_r_ddot: SVector<f64, N>,
    /// End-effector pose at `q_r` before the step.
    pub pose: Isometry3<f64>,
    /// Task error `e` before the step `(linear; angular)`.
    pub error: Vector6<f64>,
    /// Smallest singular value of `J(q_r)` and the damping `lambda` used.
    pub sigma_min: f64,
    pub damping: f64,
    /// Number of joints frozen at a bound by the SNS iteration.
    pub saturated: usize,
    /// True if the SNS iteration could not satisfy the box and the result was clipped.
    pub clipped: bool,
}

/// Pose error `e = (p_r - p; log(R_r R^T))` (base axes).
#[inline]
pub fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let ep = target.translation.vector - current.translation.vector;
    let eo: Vector3<f64> = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(ep.x, ep.y, ep.z, eo.x, eo.y, eo.z)
}

/// Adaptive damping `lambda^2(sigma_min)` (Nakamura / Maciejewski).
#[inline]
pub fn adaptive_damping_sq(sigma_min: f64, threshold: f64, lambda_max: f64) -> f64 {
    if sigma_min >= threshold {
        0.0
    } else {
        let r = sigma_min / threshold;
        lambda_max * lambda_max * (1.0 - r * r)
    }
}

/// Gradient of the joint-range criterion `H(q) = -1/(2N) sum ((q_j - qbar_j)/(range_j))^2`.
pub fn joint_range_gradient<const N: usize>(
    q: &SVector<f64, N>,
    limits: &JointLimits<N>,
) -> SVector<f64, N> {
    let mut g = SVector::zeros();
    for j in 0..N {
        let range = limits.upper[j] - limits.lower[j];
        let mid = 0.5 * (limits.upper[j] + limits.lower[j]);
        g[j] = -(q[j] - mid) / (N as f64 * range * range);
    }
    g
}

/// Smallest eigenvalue of the symmetric positive semi-definite 6x6 `a` by shifted inverse iteration
/// warm-started from `v` (updated in place with the new estimate of the eigenvector). Returns the
/// Rayleigh quotient, an upper bound of the smallest eigenvalue that converges fast near a
/// singularity, where it matters. No allocation.
pub fn smallest_eigenvalue(a: &Matrix6<f64>, v: &mut Vector6<f64>, iters: usize) -> f64 {
    smallest_eigenvalue_factor(a, v, iters).0
}

/// Cholesky factor `A = L L^T` of a symmetric positive definite 6x6 matrix, written out for speed
/// (fixed loop bounds, reciprocal diagonal stored; about 3x faster than the generic decomposition).
#[derive(Debug, Clone, Copy)]
pub struct Chol6 {
    l: [[f64; 6]; 6],
    inv_diag: [f64; 6],
}

impl Chol6 {
    /// Factorise; `None` if `a` is not (numerically) positive definite.
    #[inline]
    pub fn new(a: &Matrix6<f64>) -> Option<Self> {
        let mut l = [[0.0; 6]; 6];
        let mut inv_diag = [0.0; 6];
        for j in 0..6 {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let ljj = d.sqrt();
            l[j][j] = ljj;
            let inv = 1.0 / ljj;
            inv_diag[j] = inv;
            for i in (j + 1)..6 {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Chol6 { l, inv_diag })
    }
    /// Solve `A x = b`.
    #[inline]
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s -= self.l[i][k] * y[k];
            }
            y[i] = s * self.inv_diag[i];
        }
        let mut x = [0.0; 6];
        for i in (0..6).rev() {
            let mut s = y[i];
            for k in (i + 1)..6 {
                s -= self.l[k][i] * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
        Vector6::from(x)
    }
}

/// [`smallest_eigenvalue`] that also returns the factor of `a + shift I` and the shift.
fn smallest_eigenvalue_factor(
    a: &Matrix6<f64>,
    v: &mut Vector6<f64>,
    iters: usize,
) -> (f64, Option<Chol6>, f64) {
    let shift = 1e-9 * (1.0 + a.trace());
    let mut m = *a;
    for k in 0..6 {
        m[(k, k)] += shift;
    }
    let Some(ch) = Chol6::new(&m) else {
        return (0.0, None, shift);
    };
    if !v.iter().all(|x| x.is_finite()) || v.norm() <= 1e-6 {
        *v = Vector6::repeat(1.0 / 6f64.sqrt());
    }
    for _ in 0..iters {
        let w = ch.solve(v);
        let n = w.norm();
        if !(n > 0.0 && n.is_finite()) {
            break;
        }
        *v = w / n;
    }
    ((v.dot(&(a * *v))).max(0.0), Some(ch), shift)
}

/// Smallest singular value of `J` (square root of the smallest eigenvalue of `J J^T`), exact
/// (symmetric eigen-decomposition; for tests and diagnostics, slower than the warm-started estimate).
pub fn smallest_singular_value<const N: usize>(j: &SMatrix<f64, 6, N>) -> f64 {
    let jjt: Matrix6<f64> = j * j.transpose();
    jjt.symmetric_eigenvalues().min().max(0.0).sqrt()
}

/// Damped least-squares solve with the columns of `J` where `mask` is 0 removed:
/// returns `(J_w^T (J_w J_w^T + lambda^2 I)^-1 rhs, J_w^# J_w v0, sigma_min, lambda)`.
#[allow(clippy::type_complexity)]
fn dls<const N: usize>(
    j: &SMatrix<f64, 6, N>,
    mask: &SVector<f64, N>,
    rhs: &Vector6<f64>,
    v0: &SVector<f64, N>,
    p: &ClikParams<N>,
    dir: &mut Vector6<f64>,
    iters: usize,
) -> (SVector<f64, N>, SVector<f64, N>, f64, f64) {
    let mut jw = *j;
    for c in 0..N {
        if mask[c] == 0.0 {
            jw.column_mut(c).fill(0.0);
        }
    }
    let jjt: Matrix6<f64> = jw * jw.transpose();
    let (ev, shifted, shift) = smallest_eigenvalue_factor(&jjt, dir, iters);
    let sigma_min = ev.sqrt();
    let l2 = adaptive_damping_sq(sigma_min, p.sigma_threshold, p.damping_max);
    let v0w = v0.component_mul(mask);
    // well-conditioned (no damping needed): reuse the factor of J J^T + shift I (shift ~1e-9)
    let (factor, l2) = if l2 <= shift && shifted.is_some() {
        (shifted, shift)
    } else {
        let mut a = jjt;
        for k in 0..6 {
            a[(k, k)] += l2.max(1e-12);
        }
        (Chol6::new(&a), l2.max(1e-12))
    };
    match factor {
        Some(ch) => {
            let y = ch.solve(rhs);
            let yn = ch.solve(&(jw * v0w));
            (
                jw.transpose() * y,
                jw.transpose() * yn,
                sigma_min,
                l2.sqrt(),
            )
        }
        None => (SVector::zeros(), v0w, sigma_min, l2.sqrt()),
    }
}

/// One CLIK sample (15) towards the reference pose `x_r` with feed-forward twist `xdot_r` (base axes).
pub fn clik_step<K: ArmKinematics<N>, const N: usize>(
    p: &ClikParams<N>,
    s: &mut ClikState<N>,
    kin: &mut K,
    x_r: &Isometry3<f64>,
    xdot_r: &Vector6<f64>,
) -> ClikOutput<N> {
    let (pose, j) = kin.pose_and_jacobian(&s.q_r);
    let mut e = pose_error(x_r, &pose);
    // clamp the loop error (large jumps are not tracked in one cycle)
    let (el, ea) = p.max_error;
    let nl = e.fixed_rows::<3>(0).norm();
    if nl > el {
        let f = el / nl;
        e.fixed_rows_mut::<3>(0).scale_mut(f);
    }
    let na = e.fixed_rows::<3>(3).norm();
    if na > ea {
        let f = ea / na;
        e.fixed_rows_mut::<3>(3).scale_mut(f);
    }
    let task = xdot_r + p.kp.component_mul(&e);
    let q0 = joint_range_gradient(&s.q_r, &p.limits) * p.k_joint_limit
        + (p.q_rest - s.q_r) * p.k_posture;

    // admissible velocity box from velocity and position limits
    let mut lo = SVector::<f64, N>::zeros();
    let mut hi = SVector::<f64, N>::zeros();
    for k in 0..N {
        let v = p.limits.velocity[k];
        let a = ((p.limits.lower[k] - s.q_r[k]) / p.ts).max(-v);
        let b = ((p.limits.upper[k] - s.q_r[k]) / p.ts).min(v);
        // outside the range: only motion back towards it is allowed
        lo[k] = a.min(b.max(0.0)).min(v);
        hi[k] = b.max(a.min(0.0)).max(-v);
    }

    let mut mask = SVector::<f64, N>::repeat(1.0);
    let mut qn = SVector::<f64, N>::zeros();
    let mut qdot = SVector::<f64, N>::zeros();
    let mut sigma_min = 0.0;
    let mut damping = 0.0;
    let mut saturated = 0;
    for it in 0..=N {
        let rhs = task - j * qn;
        let (qt, pn, sm, lam) = dls(
            &j,
            &mask,
            &rhs,
            &q0,
            p,
            &mut s.sigma_dir,
            if it == 0 { 3 } else { 8 },
        );
        if it == 0 {
            sigma_min = sm;
            damping = lam;
        }
        qdot = qn + qt + (q0.component_mul(&mask) - pn);
        // most violating free joint
        let mut worst = usize::MAX;
        let mut worst_v = 1e-12;
        for k in 0..N {
            if mask[k] == 0.0 {
                continue;
            }
            let viol = (qdot[k] - hi[k]).max(lo[k] - qdot[k]);
            if viol > worst_v {
                worst_v = viol;
                worst = k;
            }
        }
        if worst == usize::MAX {
            break;
        }
        mask[worst] = 0.0;
        qn[worst] = qdot[worst].clamp(lo[worst], hi[worst]);
        saturated += 1;
        if saturated == N {
            qdot = qn;
            break;
        }
    }
    let mut clipped = false;
    for k in 0..N {
        let c = qdot[k].clamp(lo[k], hi[k]);
        if c != qdot[k] {
            clipped = true;
        }
        qdot[k] = if c.is_finite() { c } else { 0.0 };
    }
    let acc_raw = (qdot - s.q_r_dot) / p.ts;
    let acc = if p.accel_filter_tau > 0.0 {
        let a = p.ts / (p.accel_filter_tau + p.ts);
        s.q_r_ddot + (acc_raw - s.q_r_ddot) * a
    } else {
        acc_raw
    };
    s.q_r += qdot * p.ts;
    s.q_r_dot = qdot;
    s.q_r_ddot = acc;
    ClikOutput {
        q_r: s.q_r,
        q_r_dot: qdot,
        q_r_ddot: acc,
        pose,
        error: e,
        sigma_min,
        damping,
        saturated,
        clipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::DhArm;
    use nalgebra::{UnitQuaternion, Vector3};
    use proptest::prelude::*;

    fn lwr() -> DhArm<7> {
        DhArm::lwr4plus(Isometry3::translation(0.0, 0.0, 0.15))
    }
    fn q_home() -> SVector<f64, 7> {
        SVector::from([0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0])
    }

    fn run(
        p: &ClikParams<7>,
        s: &mut ClikState<7>,
        arm: &mut DhArm<7>,
        target: &Isometry3<f64>,
        steps: usize,
    ) -> (ClikOutput<7>, f64) {
        let mut out = clik_step(p, s, arm, target, &Vector6::zeros());
        let mut vmax: f64 = 0.0;
        for _ in 0..steps {
            out = clik_step(p, s, arm, target, &Vector6::zeros());
            for k in 0..7 {
                vmax = vmax.max(out.q_r_dot[k].abs() / p.limits.velocity[k]);
            }
        }
        (out, vmax)
    }

    #[test]
    fn chol6_matches_nalgebra() {
        let a = Matrix6::from_fn(|r, c| ((r * 5 + c * 11) % 7) as f64 * 0.3 - 0.8);
        let m = a * a.transpose() + Matrix6::identity() * 0.01;
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, -0.7, 0.2);
        let x = Chol6::new(&m).unwrap().solve(&b);
        let y = m.cholesky().unwrap().solve(&b);
        assert!((x - y).norm() < 1e-9 * y.norm());
        assert!((m * x - b).norm() < 1e-9);
        assert!(Chol6::new(&(-m)).is_none());
        assert!(Chol6::new(&Matrix6::zeros()).is_none());
    }

    #[test]
    fn warm_started_sigma_min_matches_eigen_decomposition() {
        let mut arm = lwr();
        let mut dir = Vector6::repeat(0.4);
        let mut q = SVector::<f64, 7>::from([0.3, 1.0, -0.2, 0.9, 0.1, 0.5, 0.0]);
        // sweep joint 4 through the elbow singularity (q4 = 0) in 1 ms steps of a 1 rad/s motion
        for k in 0..1800 {
            q[3] = 0.9 - k as f64 * 0.001;
            let (_, j) = arm.pose_and_jacobian(&q);
            let jjt: Matrix6<f64> = j * j.transpose();
            let est = smallest_eigenvalue(&jjt, &mut dir, 3).sqrt();
            let exact = smallest_singular_value(&j);
            // only the region where damping is active matters
            if exact < 0.1 {
                assert!(
                    (est - exact).abs() < 1e-3 + 0.05 * exact,
                    "k {k}: est {est} exact {exact}"
                );
            }
            assert!(est >= exact - 1e-6, "k {k}: est {est} exact {exact}");
        }
    }

    #[test]
    fn dls_tracks_reachable_pose() {
        let mut arm = lwr();
        let p = ClikParams::new(0.001, arm.limits);
        let q_goal = SVector::<f64, 7>::from([0.4, 0.7, -0.3, -1.0, 0.5, 0.8, -0.6]);
        let target = arm.pose(&q_goal);
        let mut s = ClikState::new(q_home());
        let (_, vmax) = run(&p, &mut s, &mut arm, &target, 3000);
        let e = pose_error(&target, &arm.pose(&s.q_r));
        assert!(e.fixed_rows::<3>(0).norm() < 1e-6, "{e}");
        assert!(e.fixed_rows::<3>(3).norm() < 1e-5, "{e}");
        assert!(vmax <= 1.0 + 1e-12);
    }

    #[test]
    fn tracks_a_moving_reference_with_feedforward() {
        let mut arm = lwr();
        let p = ClikParams::new(0.001, arm.limits);
        let mut s = ClikState::new(q_home());
        let x0 = arm.pose(&q_home());
        let mut worst: f64 = 0.0;
        for k in 0..4000 {
            let t = k as f64 * 0.001;
            let w = 2.0 * std::f64::consts::PI / 4.0;
            let off = Vector3::new(0.1 * (w * t).sin(), 0.1 * (1.0 - (w * t).cos()), 0.0);
            let vel = Vector3::new(0.1 * w * (w * t).cos(), 0.1 * w * (w * t).sin(), 0.0);
            let target = Isometry3::from_parts((x0.translation.vector + off).into(), x0.rotation);
            let out = clik_step(
                &p,
                &mut s,
                &mut arm,
                &target,
                &Vector6::new(vel.x, vel.y, vel.z, 0.0, 0.0, 0.0),
            );
            worst = worst.max(out.error.norm());
        }
        // feed-forward + K_p = 50: tracking error at 0.16 m/s stays sub-millimetre
        assert!(worst < 5e-4, "{worst}");
    }

    #[test]
    fn degrades_gracefully_at_singularity() {
        let mut arm = lwr();
        let p = ClikParams::new(0.001, arm.limits);
        // start stretched (singular: sigma_min = 0) and ask for a point beyond reach straight up
        let mut s = ClikState::new(SVector::from([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        let target = Isometry3::translation(0.0, 0.0, 1.6);
        let mut out = clik_step(
            &p,
            &mut s,
            &mut arm,
            &target,
            &Vector6::new(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),
        );
        assert!(
            out.sigma_min < 1e-9 && out.damping > 0.04,
            "{} {}",
            out.sigma_min,
            out.damping
        );
        for _ in 0..2000 {
            out = clik_step(
                &p,
                &mut s,
                &mut arm,
                &target,
                &Vector6::new(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),
            );
            assert!(out.q_r_dot.iter().all(|v| v.is_finite()));
            for k in 0..7 {
                assert!(out.q_r_dot[k].abs() <= p.limits.velocity[k] + 1e-12);
            }
        }
        assert!(s.q_r.iter().all(|v| v.is_finite()));
        // a lateral target from the singular pose is still approached
        let mut s = ClikState::new(SVector::zeros());
        let x = arm.pose(&s.q_r);
        let target = Isometry3::from_parts(
            (x.translation.vector + Vector3::new(0.05, 0.0, -0.02)).into(),
            x.rotation,
        );
        let (_, _) = run(&p, &mut s, &mut arm, &target, 4000);
        assert!(
            pose_error(&target, &arm.pose(&s.q_r))
                .fixed_rows::<3>(0)
                .norm()
                < 1e-3
        );
    }

    #[test]
    fn respects_joint_limits_and_keeps_task_with_redundancy() {
        let mut arm = lwr();
        // (a) position limits: joint 1 range narrowed to [-0.1, 0.1] rad, target needs 0.6 rad on it
        let mut limits = arm.limits;
        limits.lower[0] = -0.1;
        limits.upper[0] = 0.1;
        let mut p = ClikParams::new(0.001, limits);
        p.k_joint_limit = 0.0;
        let q_goal = SVector::<f64, 7>::from([0.6, 0.7, 0.2, -1.0, 0.3, 0.8, -0.6]);
        let target = arm.pose(&q_goal);
        let mut s = ClikState::new(q_home());
        let e0 = pose_error(&target, &arm.pose(&s.q_r)).norm();
        let mut sat_seen = false;
        for _ in 0..8000 {
            let out = clik_step(&p, &mut s, &mut arm, &target, &Vector6::zeros());
            sat_seen |= out.saturated > 0;
            for k in 0..7 {
                assert!(
                    s.q_r[k] >= limits.lower[k] - 1e-12 && s.q_r[k] <= limits.upper[k] + 1e-12,
                    "joint {k}: {}",
                    s.q_r[k]
                );
                assert!(out.q_r_dot[k].abs() <= limits.velocity[k] + 1e-12);
            }
        }
        assert!(sat_seen);
        let e1 = pose_error(&target, &arm.pose(&s.q_r)).norm();
        assert!(e1 < 0.2 * e0, "{e0} -> {e1}");

        // (b) velocity limit: joint 1 capped at 0.02 rad/s; the other joints take over and the task is
        // still met exactly (SNS keeps the task, it does not just crop)
        let mut limits = arm.limits;
        limits.velocity[0] = 0.02;
        let mut p = ClikParams::new(0.001, limits);
        p.k_joint_limit = 0.0;
        let q_goal = SVector::<f64, 7>::from([0.3, 0.6, -0.2, -1.1, 0.2, 0.7, 0.1]);
        let target = arm.pose(&q_goal);
        let mut s = ClikState::new(q_home());
        let mut sat = 0;
        let mut out = clik_step(&p, &mut s, &mut arm, &target, &Vector6::zeros());
        for _ in 0..6000 {
            out = clik_step(&p, &mut s, &mut arm, &target, &Vector6::zeros());
            sat += out.saturated;
            assert!(out.q_r_dot[0].abs() <= 0.02 + 1e-12);
        }
        assert!(sat > 0 && !out.clipped);
        let e = pose_error(&target, &arm.pose(&s.q_r));
        assert!(e.norm() < 1e-6, "{e}");
    }

    #[test]
    fn planar_redundant_arm_closed_form() {
        // 3R planar arm, unit links: reaching (1.5, 1.0) with orientation free is not expressible in 6D,
        // so fix the orientation too: rotation about z by 0.9 rad. 3 joints for 3 planar DoF.
        let mut arm = DhArm::planar([1.0, 1.0, 1.0], JointLimits::unlimited(10.0));
        let mut p = ClikParams::new(0.001, arm.limits);
        p.k_joint_limit = 0.0;
        let target = Isometry3::from_parts(
            Vector3::new(1.5, 1.0, 0.0).into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.9),
        );
        let mut s = ClikState::new(SVector::from([0.3, 0.3, 0.3]));
        for _ in 0..5000 {
            clik_step(&p, &mut s, &mut arm, &target, &Vector6::zeros());
        }
        let q = s.q_r;
        // closed form: sum of angles = 0.9, wrist point = target - (cos .9, sin .9)
        assert!((q.sum() - 0.9).abs() < 1e-6);
        let w = Vector3::new(1.5 - 0.9f64.cos(), 1.0 - 0.9f64.sin(), 0.0);
        let fk = Vector3::new(
            q[0].cos() + (q[0] + q[1]).cos(),
            q[0].sin() + (q[0] + q[1]).sin(),
            0.0,
        );
        assert!((fk - w).norm() < 1e-6);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn output_is_finite_and_within_limits(q in proptest::array::uniform7(-2.0..2.0f64),
                                              dx in proptest::array::uniform6(-2.0..2.0f64),
                                              v in proptest::array::uniform6(-1.0..1.0f64)) {
            let mut arm = lwr();
            let p = ClikParams::new(0.001, arm.limits);
            let mut s = ClikState::new(SVector::from(q));
            let x = arm.pose(&s.q_r);
            let target = Isometry3::from_parts((x.translation.vector + Vector3::new(dx[0], dx[1], dx[2]) * 0.3).into(),
                UnitQuaternion::from_scaled_axis(Vector3::new(dx[3], dx[4], dx[5])) * x.rotation);
            for _ in 0..20 {
                let out = clik_step(&p, &mut s, &mut arm, &target, &Vector6::from(v));
                for k in 0..7 {
                    prop_assert!(out.q_r_dot[k].is_finite() && out.q_r_dot[k].abs() <= p.limits.velocity[k] + 1e-12);
                    prop_assert!(s.q_r[k] >= p.limits.lower[k] - 1e-9 && s.q_r[k] <= p.limits.upper[k] + 1e-9);
                }
            }
        }
    }
}

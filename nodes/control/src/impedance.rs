//! Distributed impedance (28) of one arm: `M_i Delta xddot + D_i Delta xdot + K_i Delta x = Delta f_i`,
//! discretised at `Ts`, with its stability check.
//!
//! # State and orientation
//! The deflection is `Delta x = (Delta p; theta)` with `theta` the rotation vector of the rotational
//! deflection `Delta R = exp(theta)` (no Euler angles); the state is `z = (Delta p, theta, Delta p_dot,
//! theta_dot)`. (28) is integrated linearly in these exponential coordinates; the outputs are the pose
//! offset `(Delta p, exp(theta))` and the twist `(Delta p_dot, J_l(theta) theta_dot)`, which is exactly
//! the angular velocity of `exp(theta(t))` (so pose and twist outputs are consistent). For rotations
//! about a fixed axis this is the exact rigid-body impedance; otherwise it differs by `O(|theta| |omega|)`.
//! All quantities are in the arm base axes at the end effector.
//!
//! # Discretisation
//! - [`Discretisation::ExactZoh`] (default): exact zero-order-hold discretisation
//!   `z+ = Phi z + Gamma u`, `Phi = exp(A Ts)`, `Gamma = int_0^Ts exp(A s) ds B`, computed once from the
//!   matrix exponential of `[A B; 0 0]`. Stable for every stable continuous impedance and any `Ts`, and
//!   exact for a force held constant over the sample.
//! - [`Discretisation::SemiImplicitEuler`]: `v+ = v + Ts M^-1 (u - D v - K x)`, `x+ = x + Ts v+`;
//!   conditionally stable (the check below refuses stiff gains at a long `Ts`).
//!
//! Both are the same linear map per step (`Phi`, `Gamma` precomputed): 12x12 times 12 plus 12x6 times 6.

use crate::errors::ControlError;
use crate::so3::{exp_quat, left_jacobian};
use nalgebra::{
    DMatrix, Isometry3, Matrix3, Matrix6, SMatrix, SVector, Translation3, Vector3, Vector6,
};

/// Discretisation scheme of (28).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Discretisation {
    #[default]
    ExactZoh,
    SemiImplicitEuler,
}

/// Mass, damping and stiffness matrices `M_i, D_i, K_i` of (28) (arm base axes, at the end effector).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpedanceGains {
    pub m: Matrix6<f64>,
    pub d: Matrix6<f64>,
    pub k: Matrix6<f64>,
}

fn blockdiag(a: f64, b: f64) -> Matrix6<f64> {
    Matrix6::from_diagonal(&Vector6::new(a, a, a, b, b, b))
}

impl ImpedanceGains {
    /// Block-isotropic gains `diag(x_t I3, x_r I3)` for M, D and K.
    pub fn block_isotropic(m_t: f64, m_r: f64, d_t: f64, d_r: f64, k_t: f64, k_r: f64) -> Self {
        ImpedanceGains {
            m: blockdiag(m_t, m_r),
            d: blockdiag(d_t, d_r),
            k: blockdiag(k_t, k_r),
        }
    }
    /// Section IV-B: `M = diag(6 I3 kg, 0.5 I3 kg m^2)`, `D = diag(200 I3 N s/m, 10 I3 N m s/rad)`,
    /// `K = diag(200 I3 N/m, 10 I3 N m/rad)`.
    pub fn paper() -> Self {
        Self::block_isotropic(6.0, 0.5, 200.0, 10.0, 200.0, 10.0)
    }
}

/// Result of the stability check of the discretised impedance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityReport {
    /// Spectral radius of the discrete transition matrix `Phi`.
    pub spectral_radius: f64,
}

fn check_sym(name: &str, m: &Matrix6<f64>) -> Result<(), ControlError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(ControlError::param(name, "has a non-finite entry"));
    }
    let asym = (m - m.transpose()).amax();
    if asym > 1e-9 * (1.0 + m.amax()) {
        return Err(ControlError::param(
            name,
            format!("is not symmetric (max |A - A^T| = {asym:.3e})"),
        ));
    }
    Ok(())
}

fn min_eig(m: &Matrix6<f64>) -> f64 {
    m.symmetric_eigenvalues().min()
}

/// Continuous system matrices `A = [0 I; -M^-1 K  -M^-1 D]`, `B = [0; M^-1]` after validating the gains.
fn continuous(
    g: &ImpedanceGains,
) -> Result<(SMatrix<f64, 12, 12>, SMatrix<f64, 12, 6>), ControlError> {
    check_sym("M", &g.m)?;
    check_sym("D", &g.d)?;
    check_sym("K", &g.k)?;
    let minv =
        g.m.cholesky()
            .ok_or_else(|| ControlError::param("M", "is not positive definite"))?
            .inverse();
    let md = min_eig(&g.d);
    if md < -1e-12 {
        return Err(ControlError::param(
            "D",
            format!("is not positive semi-definite (smallest eigenvalue {md:.4})"),
        ));
    }
    let mk = min_eig(&g.k);
    if mk < -1e-12 {
        return Err(ControlError::param(
            "K",
            format!("is not positive semi-definite (smallest eigenvalue {mk:.4})"),
        ));
    }
    let mut a = SMatrix::<f64, 12, 12>::zeros();
    a.fixed_view_mut::<6, 6>(0, 6)
        .copy_from(&Matrix6::identity());
    a.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-minv * g.k));
    a.fixed_view_mut::<6, 6>(6, 6).copy_from(&(-minv * g.d));
    let mut b = SMatrix::<f64, 12, 6>::zeros();
    b.fixed_view_mut::<6, 6>(6, 0).copy_from(&minv);
    Ok((a, b))
}

fn discretise(
    g: &ImpedanceGains,
    ts: f64,
    scheme: Discretisation,
) -> Result<(SMatrix<f64, 12, 12>, SMatrix<f64, 12, 6>), ControlError> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(ControlError::param(
            "Ts",
            format!("must be a positive finite sample time, got {ts}"),
        ));
    }
    let (a, b) = continuous(g)?;
    match scheme {
        Discretisation::ExactZoh => {
            let mut aug = DMatrix::<f64>::zeros(18, 18);
            aug.view_mut((0, 0), (12, 12)).copy_from(&(a * ts));
            aug.view_mut((0, 12), (12, 6)).copy_from(&(b * ts));
            let e = aug.exp();
            let phi: SMatrix<f64, 12, 12> = e
                .view((0, 0), (12, 12))
                .into_owned()
                .fixed_view::<12, 12>(0, 0)
                .into_owned();
            let gam: SMatrix<f64, 12, 6> = e
                .view((0, 12), (12, 6))
                .into_owned()
                .fixed_view::<12, 6>(0, 0)
                .into_owned();
            if phi.iter().chain(gam.iter()).any(|x| !x.is_finite()) {
                return Err(ControlError::UnstableImpedance {
                    reason: "matrix exponential overflowed (gains far too large for Ts)".into(),
                });
            }
            Ok((phi, gam))
        }
        Discretisation::SemiImplicitEuler => {
            let mk = a.fixed_view::<6, 6>(6, 0).into_owned(); // -M^-1 K
            let md = a.fixed_view::<6, 6>(6, 6).into_owned(); // -M^-1 D
            let minv = b.fixed_view::<6, 6>(6, 0).into_owned();
            let i = Matrix6::identity();
            let mut phi = SMatrix::<f64, 12, 12>::zeros();
            // v+ = Ts mk x + (I + Ts md) v + Ts minv u ; x+ = x + Ts v+
            phi.fixed_view_mut::<6, 6>(6, 0).copy_from(&(mk * ts));
            phi.fixed_view_mut::<6, 6>(6, 6).copy_from(&(i + md * ts));
            phi.fixed_view_mut::<6, 6>(0, 0)
                .copy_from(&(i + mk * (ts * ts)));
            phi.fixed_view_mut::<6, 6>(0, 6)
                .copy_from(&((i + md * ts) * ts));
            let mut gam = SMatrix::<f64, 12, 6>::zeros();
            gam.fixed_view_mut::<6, 6>(6, 0).copy_from(&(minv * ts));
            gam.fixed_view_mut::<6, 6>(0, 0)
                .copy_from(&(minv * (ts * ts)));
            Ok((phi, gam))
        }
    }
}

fn spectral_radius(phi: &SMatrix<f64, 12, 12>) -> f64 {
    let d = DMatrix::from_iterator(12, 12, phi.iter().cloned());
    match d.try_schur(1e-14, 10_000) {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max),
        None => f64::NAN,
    }
}

/// Stability check of the discretised impedance (28) (used to refuse a bad parameter update):
/// validates `M` (symmetric positive definite), `D`, `K` (symmetric positive semi-definite), `Ts`,
/// and requires the spectral radius of the discrete transition matrix to be below 1.
pub fn impedance_stability(
    gains: &ImpedanceGains,
    ts: f64,
    scheme: Discretisation,
) -> Result<StabilityReport, ControlError> {
    let (phi, _) = discretise(gains, ts, scheme)?;
    let r = spectral_radius(&phi);
    if !r.is_finite() {
        return Err(ControlError::UnstableImpedance {
            reason: "eigenvalues of the discrete system are not finite".into(),
        });
    }
    if r >= 1.0 - 1e-12 {
        let why = if min_eig(&gains.k) <= 1e-12 {
            "K is singular: a deflection in its null direction never returns (marginally stable)"
                .to_string()
        } else if scheme == Discretisation::SemiImplicitEuler {
            format!("semi-implicit Euler at Ts = {ts} s is too coarse for these gains (use ExactZoh or a smaller Ts)")
        } else {
            "the continuous impedance has no damping in some direction".to_string()
        };
        return Err(ControlError::UnstableImpedance {
            reason: format!("spectral radius {r:.6} >= 1: {why}"),
        });
    }
    Ok(StabilityReport { spectral_radius: r })
}

/// Discretised impedance (28): immutable parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteImpedance {
    pub gains: ImpedanceGains,
    pub ts: f64,
    pub scheme: Discretisation,
    pub spectral_radius: f64,
    phi: SMatrix<f64, 12, 12>,
    gamma: SMatrix<f64, 12, 6>,
}

impl DiscreteImpedance {
    /// Discretise and check (refuses unstable or malformed gains with the reason).
    pub fn new(
        gains: ImpedanceGains,
        ts: f64,
        scheme: Discretisation,
    ) -> Result<Self, ControlError> {
        let rep = impedance_stability(&gains, ts, scheme)?;
        let (phi, gamma) = discretise(&gains, ts, scheme)?;
        Ok(DiscreteImpedance {
            gains,
            ts,
            scheme,
            spectral_radius: rep.spectral_radius,
            phi,
            gamma,
        })
    }
    pub fn transition(&self) -> &SMatrix<f64, 12, 12> {
        &self.phi
    }
    pub fn input_matrix(&self) -> &SMatrix<f64, 12, 6> {
        &self.gamma
    }
}

/// Mutable state of (28): `z = (Delta p, theta, Delta p_dot, theta_dot)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImpedanceState {
    pub z: SVector<f64, 12>,
}

/// Output of one impedance step: `Delta x_imp` (pose offset) and `Delta xdot_imp` (twist).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpedanceOutput {
    /// `(Delta p, exp(theta))`: the translation is added to the suspension point, the rotation
    /// pre-multiplies its orientation (base axes).
    pub offset: Isometry3<f64>,
    /// `(Delta p_dot; omega)` with `omega = J_l(theta) theta_dot` (base axes).
    pub twist: Vector6<f64>,
}

impl ImpedanceState {
    /// Current output without stepping.
    pub fn output(&self) -> ImpedanceOutput {
        let dp = Vector3::new(self.z[0], self.z[1], self.z[2]);
        let th = Vector3::new(self.z[3], self.z[4], self.z[5]);
        let dv = Vector3::new(self.z[6], self.z[7], self.z[8]);
        let thd = Vector3::new(self.z[9], self.z[10], self.z[11]);
        let jl: Matrix3<f64> = left_jacobian(&th);
        let w = jl * thd;
        ImpedanceOutput {
            offset: Isometry3::from_parts(Translation3::from(dp), exp_quat(&th)),
            twist: Vector6::new(dv.x, dv.y, dv.z, w.x, w.y, w.z),
        }
    }
    /// Deflection `(Delta p; theta)`.
    pub fn deflection(&self) -> Vector6<f64> {
        self.z.fixed_rows::<6>(0).into_owned()
    }
}

/// One sample of the distributed impedance (28) driven by the gravity-compensated wrench
/// `Delta f_i = h_i - h_i,g` (base axes, at the end effector), held over the sample.
#[inline]
pub fn impedance_step(
    p: &DiscreteImpedance,
    s: &mut ImpedanceState,
    delta_f: &Vector6<f64>,
) -> ImpedanceOutput {
    s.z = p.phi * s.z + p.gamma * delta_f;
    s.output()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic step response of m x'' + d x' + k x = F from rest (overdamped or underdamped).
    fn analytic(m: f64, d: f64, k: f64, f: f64, t: f64) -> (f64, f64) {
        let disc = d * d - 4.0 * m * k;
        let xs = f / k;
        if disc > 0.0 {
            let r1 = (-d + disc.sqrt()) / (2.0 * m);
            let r2 = (-d - disc.sqrt()) / (2.0 * m);
            let x = xs * (1.0 + (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r1 - r2));
            let v = xs * (r1 * r2 * ((r1 * t).exp() - (r2 * t).exp())) / (r1 - r2);
            (x, v)
        } else {
            let a = -d / (2.0 * m);
            let w = (-disc).sqrt() / (2.0 * m);
            let x = xs * (1.0 - (a * t).exp() * ((w * t).cos() - a / w * (w * t).sin()));
            let v = xs * (a * t).exp() * (w * w + a * a) / w * (w * t).sin();
            (x, v)
        }
    }

    #[test]
    fn step_response_matches_continuous_second_order() {
        let p = DiscreteImpedance::new(ImpedanceGains::paper(), 0.001, Discretisation::ExactZoh)
            .unwrap();
        let mut s = ImpedanceState::default();
        let f = Vector6::new(10.0, 0.0, -5.0, 0.0, 0.3, 0.0);
        let mut max_err: f64 = 0.0;
        for k in 1..=5000 {
            let out = impedance_step(&p, &mut s, &f);
            let t = k as f64 * 0.001;
            let (x, v) = analytic(6.0, 200.0, 200.0, 10.0, t);
            let (xz, _) = analytic(6.0, 200.0, 200.0, -5.0, t);
            let (th, thd) = analytic(0.5, 10.0, 10.0, 0.3, t);
            max_err = max_err
                .max((out.offset.translation.x - x).abs())
                .max((out.twist[0] - v).abs())
                .max((out.offset.translation.z - xz).abs())
                .max((out.offset.rotation.scaled_axis().y - th).abs())
                .max((out.twist[4] - thd).abs());
        }
        assert!(max_err < 1e-10, "max error {max_err}");
        // steady state F/K
        assert!((s.z[0] - 0.05).abs() < 1e-3);
    }

    #[test]
    fn underdamped_and_semi_implicit() {
        let g = ImpedanceGains::block_isotropic(2.0, 0.1, 20.0, 0.5, 800.0, 30.0);
        let exact = DiscreteImpedance::new(g, 0.001, Discretisation::ExactZoh).unwrap();
        let sie = DiscreteImpedance::new(g, 0.001, Discretisation::SemiImplicitEuler).unwrap();
        let (mut s1, mut s2) = (ImpedanceState::default(), ImpedanceState::default());
        let f = Vector6::new(4.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut e1, mut e2): (f64, f64) = (0.0, 0.0);
        for k in 1..=2000 {
            let o1 = impedance_step(&exact, &mut s1, &f);
            let o2 = impedance_step(&sie, &mut s2, &f);
            let (x, _) = analytic(2.0, 20.0, 800.0, 4.0, k as f64 * 0.001);
            e1 = e1.max((o1.offset.translation.x - x).abs());
            e2 = e2.max((o2.offset.translation.x - x).abs());
        }
        assert!(e1 < 1e-11, "{e1}");
        assert!(e2 < 5e-5 && e2 > e1, "{e2}"); // first-order accurate: within 1 % of the 5 mm deflection
    }

    #[test]
    fn stability_check_refuses_bad_gains() {
        let paper =
            impedance_stability(&ImpedanceGains::paper(), 0.001, Discretisation::ExactZoh).unwrap();
        assert!(paper.spectral_radius < 1.0 && paper.spectral_radius > 0.99);
        let mut neg = ImpedanceGains::paper();
        neg.d[(0, 0)] = -50.0;
        assert!(matches!(
            impedance_stability(&neg, 0.001, Discretisation::ExactZoh),
            Err(ControlError::InvalidParameter { .. })
        ));
        let mut zero_m = ImpedanceGains::paper();
        zero_m.m[(4, 4)] = 0.0;
        let e = impedance_stability(&zero_m, 0.001, Discretisation::ExactZoh).unwrap_err();
        assert!(e.to_string().contains("M"), "{e}");
        let mut no_k = ImpedanceGains::paper();
        no_k.k[(1, 1)] = 0.0;
        let e = impedance_stability(&no_k, 0.001, Discretisation::ExactZoh).unwrap_err();
        assert!(e.to_string().contains("singular"), "{e}");
        // stiff gains at a coarse Ts: semi-implicit Euler goes unstable, the exact scheme does not
        let stiff = ImpedanceGains::block_isotropic(0.1, 0.01, 1.0, 0.01, 1.0e5, 1.0e3);
        assert!(impedance_stability(&stiff, 0.01, Discretisation::SemiImplicitEuler).is_err());
        assert!(impedance_stability(&stiff, 0.01, Discretisation::ExactZoh).is_ok());
        assert!(
            impedance_stability(&ImpedanceGains::paper(), -1.0, Discretisation::ExactZoh).is_err()
        );
        let mut asym = ImpedanceGains::paper();
        asym.k[(0, 1)] = 3.0;
        assert!(impedance_stability(&asym, 0.001, Discretisation::ExactZoh)
            .unwrap_err()
            .to_string()
            .contains("symmetric"));
    }

    #[test]
    fn angular_output_is_derivative_of_rotation() {
        let p = DiscreteImpedance::new(ImpedanceGains::paper(), 0.001, Discretisation::ExactZoh)
            .unwrap();
        let mut s = ImpedanceState::default();
        let f = Vector6::new(0.0, 0.0, 0.0, 2.0, -3.0, 1.0);
        let mut prev = s.output();
        for _ in 0..300 {
            let out = impedance_step(&p, &mut s, &f);
            let w_num =
                (out.offset.rotation * prev.offset.rotation.inverse()).scaled_axis() / 0.001;
            let w_mid = (out.twist + prev.twist) * 0.5;
            assert!(
                (w_num - w_mid.fixed_rows::<3>(3)).norm() < 2e-3 * (1.0 + w_num.norm()),
                "{w_num} {w_mid}"
            );
            prev = out;
        }
    }
}

//! Internal and external wrench components, eqs. (24) and (26), and the moving-average filter used on
//! the recorded wrenches (section IV-B, `T_ma = 300 ms`).

use crate::errors::ControlError;
use crate::object::GraspMatrix;
use nalgebra::{SVector, Vector3, Vector6};

/// External part (26): `f_ext^o = G^dagger G f^o`, the per-arm wrenches that move the object.
pub fn external_wrench<const N: usize>(
    g: &GraspMatrix<N>,
    f: &[SVector<f64, 6>; N],
) -> [SVector<f64, 6>; N] {
    g.distribute(&g.object_wrench(f))
}

/// Internal part (24): `f_int^o = (I - G^dagger G) f^o`, the per-arm wrenches in the null space of `G`
/// (stress on the object, no net motion).
pub fn internal_wrench<const N: usize>(
    g: &GraspMatrix<N>,
    f: &[SVector<f64, 6>; N],
) -> [SVector<f64, 6>; N] {
    let ext = external_wrench(g, f);
    core::array::from_fn(|i| f[i] - ext[i])
}

/// Largest team [`extract_internal_wrench`] handles (its const-generic dispatch of `GraspMatrix<N>`).
pub const MAX_TEAM: usize = 8;

fn extract_n<const N: usize>(rho: &[Vector3<f64>], f: &[Vector6<f64>], out: &mut [Vector6<f64>]) {
    let g = GraspMatrix::<N>::new(core::array::from_fn(|i| rho[i]));
    let fa: [Vector6<f64>; N] = core::array::from_fn(|i| f[i]);
    out[..N].copy_from_slice(&internal_wrench(&g, &fa));
}

/// The internal force component extracted according to (24), `f_int^o = (I - G^dagger G) f^o` with the
/// no-squeeze inverse `G^dagger` (25), for a team whose size is known at run time only (1..=[`MAX_TEAM`]
/// arms; the const-generic [`internal_wrench`] underneath): `rho` the grasp points, `f` the wrenches
/// `f_i^o` (object axes, at the grasp points), `internal[i]` receives `f_int,i^o` (the first `f.len()`
/// entries). The external part (26) is `f - internal`. Allocation free; a size mismatch is an error,
/// never a panic.
pub fn extract_internal_wrench(
    rho: &[Vector3<f64>],
    f: &[Vector6<f64>],
    internal: &mut [Vector6<f64>],
) -> Result<(), ControlError> {
    let n = f.len();
    if rho.len() != n || internal.len() < n || n == 0 || n > MAX_TEAM {
        return Err(ControlError::TeamSize {
            grasps: rho.len(),
            wrenches: n,
            outputs: internal.len(),
            max: MAX_TEAM,
        });
    }
    match n {
        1 => extract_n::<1>(rho, f, internal),
        2 => extract_n::<2>(rho, f, internal),
        3 => extract_n::<3>(rho, f, internal),
        4 => extract_n::<4>(rho, f, internal),
        5 => extract_n::<5>(rho, f, internal),
        6 => extract_n::<6>(rho, f, internal),
        7 => extract_n::<7>(rho, f, internal),
        _ => extract_n::<8>(rho, f, internal),
    }
    Ok(())
}

/// Moving-average filter with a fixed window of `D`-vectors: O(1) per sample (running sum with
/// Neumaier compensation, so it does not drift over hours of samples), no allocation after `new`.
/// Until the window is full it averages the samples seen so far.
#[derive(Debug, Clone)]
pub struct MovingAverage<const D: usize> {
    buf: Vec<SVector<f64, D>>,
    head: usize,
    len: usize,
    sum: SVector<f64, D>,
    comp: SVector<f64, D>,
}

impl<const D: usize> MovingAverage<D> {
    /// Window of `window` samples (at least 1), e.g. `(0.3 / Ts).round()` for the paper's 300 ms.
    pub fn new(window: usize) -> Self {
        let w = window.max(1);
        MovingAverage {
            buf: vec![SVector::zeros(); w],
            head: 0,
            len: 0,
            sum: SVector::zeros(),
            comp: SVector::zeros(),
        }
    }
    /// Window for a duration `t_window` at sample period `ts`.
    pub fn with_duration(t_window: f64, ts: f64) -> Self {
        Self::new((t_window / ts).round().max(1.0) as usize)
    }
    pub fn window(&self) -> usize {
        self.buf.len()
    }
    fn add(&mut self, x: &SVector<f64, D>) {
        for k in 0..D {
            let s = self.sum[k];
            let t = s + x[k];
            if s.abs() >= x[k].abs() {
                self.comp[k] += (s - t) + x[k];
            } else {
                self.comp[k] += (x[k] - t) + s;
            }
            self.sum[k] = t;
        }
    }
    /// Push one sample, return the current average.
    pub fn push(&mut self, x: SVector<f64, D>) -> SVector<f64, D> {
        if self.len == self.buf.len() {
            let old = -self.buf[self.head];
            self.add(&old);
        } else {
            self.len += 1;
        }
        self.add(&x);
        self.buf[self.head] = x;
        self.head = (self.head + 1) % self.buf.len();
        self.value()
    }
    /// Current average (zero before the first sample).
    pub fn value(&self) -> SVector<f64, D> {
        if self.len == 0 {
            return SVector::zeros();
        }
        (self.sum + self.comp) / self.len as f64
    }
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.sum = SVector::zeros();
        self.comp = SVector::zeros();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector3, Vector6};
    use proptest::prelude::*;

    fn g4() -> GraspMatrix<4> {
        GraspMatrix::new([
            Vector3::new(0.39, -0.24, 0.0),
            Vector3::new(0.39, 0.24, 0.0),
            Vector3::new(-0.39, -0.28, 0.0),
            Vector3::new(-0.39, 0.28, 0.0),
        ])
    }

    #[test]
    fn equal_and_opposite_squeeze_is_internal() {
        let g = g4();
        // arms 1 and 4 squeeze along the line joining their grasp points, arms 2, 3 idle
        let d = (g.rho[3] - g.rho[0]).normalize() * 12.0;
        let mut f = [Vector6::zeros(); 4];
        f[0] = Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0);
        f[3] = Vector6::new(-d.x, -d.y, -d.z, 0.0, 0.0, 0.0);
        let ext = external_wrench(&g, &f);
        let int = internal_wrench(&g, &f);
        for i in 0..4 {
            assert!(ext[i].norm() < 1e-12, "ext {i} = {}", ext[i]);
            assert!((int[i] - f[i]).norm() < 1e-12);
        }
    }

    #[test]
    fn pure_weight_share_is_external() {
        let g = g4();
        let f: [Vector6<f64>; 4] = g.distribute(&Vector6::new(0.0, 0.0, 31.4, 0.0, 0.0, 0.0));
        let int = internal_wrench(&g, &f);
        for x in int {
            assert!(x.norm() < 1e-12);
        }
    }

    /// Closed form, two arms at rho_1 = (a, 0, 0), rho_2 = (-a, 0, 0), no-squeeze inverse (25)
    /// `G^dagger w = ((f / N; (tau - rho_i x f) / N))_i`: a pure squeeze (f, 0, 0; 0) / (-f, 0, 0; 0) is all
    /// internal; the equal share of a lift is all external; arm 1 alone pushing (0, 0, F) exerts
    /// w = (0, 0, F; 0, -aF, 0), whose share is (0, 0, F/2; 0) for arm 1 and (0, 0, F/2; 0, -aF, 0) for
    /// arm 2, so the internal parts are (0, 0, F/2; 0) and (0, 0, -F/2; 0, aF, 0).
    #[test]
    fn extracted_internal_wrench_of_two_arms_in_closed_form() {
        let a = 0.4;
        let rho = [Vector3::new(a, 0.0, 0.0), Vector3::new(-a, 0.0, 0.0)];
        let mut int = [Vector6::zeros(); 2];
        let squeeze = [
            Vector6::new(3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(-3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        extract_internal_wrench(&rho, &squeeze, &mut int).unwrap();
        assert!((int[0] - squeeze[0]).norm() < 1e-12 && (int[1] - squeeze[1]).norm() < 1e-12);
        // the no-squeeze share of a lift (0, 0, 10; 0): (0, 0, 5; -rho_i x (0, 0, 5)) per arm
        let lift = [
            Vector6::new(0.0, 0.0, 5.0, 0.0, 5.0 * a, 0.0),
            Vector6::new(0.0, 0.0, 5.0, 0.0, -5.0 * a, 0.0),
        ];
        extract_internal_wrench(&rho, &lift, &mut int).unwrap();
        assert!(int.iter().all(|w| w.norm() < 1e-12), "{int:?}");
        let big_f = 10.0;
        let one = [
            Vector6::new(0.0, 0.0, big_f, 0.0, 0.0, 0.0),
            Vector6::zeros(),
        ];
        extract_internal_wrench(&rho, &one, &mut int).unwrap();
        let want1 = Vector6::new(0.0, 0.0, big_f / 2.0, 0.0, 0.0, 0.0);
        let want2 = Vector6::new(0.0, 0.0, -big_f / 2.0, 0.0, a * big_f, 0.0);
        assert!((int[0] - want1).norm() < 1e-12, "{}", int[0]);
        assert!((int[1] - want2).norm() < 1e-12, "{}", int[1]);
    }

    #[test]
    fn extracted_internal_wrench_matches_the_fixed_size_one_for_every_team_size() {
        let all = g4().rho;
        let rho: Vec<Vector3<f64>> = (0..MAX_TEAM)
            .map(|i| all[i % 4] + Vector3::new(0.0, 0.0, 0.01 * i as f64))
            .collect();
        let f: Vec<Vector6<f64>> = (0..MAX_TEAM)
            .map(|i| Vector6::from_fn(|r, _| ((i * 6 + r) as f64 * 0.37).sin() * 10.0))
            .collect();
        let mut out = [Vector6::zeros(); MAX_TEAM];
        extract_internal_wrench(&rho[..4], &f[..4], &mut out).unwrap();
        let want = internal_wrench(&g4_with(&rho), &core::array::from_fn(|i| f[i]));
        for i in 0..4 {
            assert!((out[i] - want[i]).norm() < 1e-12);
        }
        for n in 1..=MAX_TEAM {
            extract_internal_wrench(&rho[..n], &f[..n], &mut out).unwrap();
            // (24) is a projector onto the null space of G: the internal parts exert no net wrench
            let net: Vector6<f64> = (0..n)
                .map(|i| {
                    let fi = Vector3::new(out[i][0], out[i][1], out[i][2]);
                    let ti = Vector3::new(out[i][3], out[i][4], out[i][5]) + rho[i].cross(&fi);
                    Vector6::new(fi.x, fi.y, fi.z, ti.x, ti.y, ti.z)
                })
                .sum();
            assert!(net.norm() < 1e-10, "n = {n}: net {net}");
            // and idempotent: the internal part of an internal part is itself
            let once = out;
            extract_internal_wrench(&rho[..n], &once[..n], &mut out).unwrap();
            for i in 0..n {
                assert!((out[i] - once[i]).norm() < 1e-10, "n = {n}, arm {i}");
            }
        }
    }

    fn g4_with(rho: &[Vector3<f64>]) -> GraspMatrix<4> {
        GraspMatrix::new(core::array::from_fn(|i| rho[i]))
    }

    #[test]
    fn extract_internal_wrench_refuses_a_wrong_size() {
        let mut out = [Vector6::zeros(); 9];
        let e = extract_internal_wrench(&[Vector3::zeros(); 9], &[Vector6::zeros(); 9], &mut out)
            .unwrap_err();
        assert!(e.to_string().contains("1..=8"), "{e}");
        let e = extract_internal_wrench(&[Vector3::zeros(); 3], &[Vector6::zeros(); 2], &mut out)
            .unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::TeamSize {
                    grasps: 3,
                    wrenches: 2,
                    ..
                }
            ),
            "{e}"
        );
        let mut small = [Vector6::zeros(); 1];
        assert!(extract_internal_wrench(
            &[Vector3::zeros(); 2],
            &[Vector6::zeros(); 2],
            &mut small
        )
        .is_err());
        assert!(extract_internal_wrench(&[], &[], &mut out).is_err());
    }

    proptest! {
        #[test]
        fn internal_plus_external_and_null_space(f in proptest::array::uniform4(proptest::array::uniform6(-30.0..30.0f64))) {
            let g = g4();
            let f = f.map(Vector6::from);
            let int = internal_wrench(&g, &f);
            let ext = external_wrench(&g, &f);
            for i in 0..4 { prop_assert!((int[i] + ext[i] - f[i]).norm() < 1e-10); }
            prop_assert!(g.object_wrench(&int).norm() < 1e-10);
            // projector is idempotent
            let ext2 = external_wrench(&g, &ext);
            for i in 0..4 { prop_assert!((ext2[i] - ext[i]).norm() < 1e-10); }
        }

        #[test]
        fn moving_average_matches_naive(xs in proptest::collection::vec(-100.0..100.0f64, 1..200), w in 1usize..40) {
            let mut ma = MovingAverage::<1>::new(w);
            for (k, x) in xs.iter().enumerate() {
                let got = ma.push(SVector::<f64, 1>::new(*x))[0];
                let lo = (k + 1).saturating_sub(w);
                let naive: f64 = xs[lo..=k].iter().sum::<f64>() / (k + 1 - lo) as f64;
                prop_assert!((got - naive).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn moving_average_window_for_300ms() {
        let ma = MovingAverage::<6>::with_duration(0.3, 0.001);
        assert_eq!(ma.window(), 300);
    }
}

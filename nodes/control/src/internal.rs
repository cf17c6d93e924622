//! Internal and external wrench components, eqs. (24) and (26), and the moving-average filter used on
//! the recorded wrenches (section IV-B, `T_ma = 300 ms`).

use crate::object::GraspMatrix;
use nalgebra::SVector;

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

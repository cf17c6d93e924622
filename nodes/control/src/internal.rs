//! The moving-average filter used on the recorded wrenches (section IV-B, `T_ma = 300 ms`). The
//! internal and external wrench components (24) / (26) themselves are in [`crate::team`].

use nalgebra::SVector;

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
    use proptest::prelude::*;

    proptest! {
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

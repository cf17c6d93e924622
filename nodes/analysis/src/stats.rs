//! Statistics of sampled signals: mean, (population) standard deviation, peaks.

use serde::{Deserialize, Serialize};

/// Mean and population standard deviation (`sqrt(mean((x - mean)^2))`), two-pass.
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// A peak of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Time (s, from the trajectory start).
    pub t: f64,
    pub value: f64,
}

/// Local maxima of `y(t)` above `threshold`, at least `min_separation` apart: of two maxima
/// closer than that the larger stays. Sorted by time. A plateau counts once (its first sample).
pub fn peaks(t: &[f64], y: &[f64], threshold: f64, min_separation: f64) -> Vec<Peak> {
    let n = y.len().min(t.len());
    let mut cand: Vec<Peak> = Vec::new();
    for i in 0..n {
        let left = if i == 0 { f64::NEG_INFINITY } else { y[i - 1] };
        // next different sample to the right (plateaus)
        let mut j = i + 1;
        while j < n && y[j] == y[i] {
            j += 1;
        }
        let right = if j >= n { f64::NEG_INFINITY } else { y[j] };
        if y[i] > threshold && y[i] > left && y[i] > right {
            cand.push(Peak {
                t: t[i],
                value: y[i],
            });
        }
    }
    // non-maximum suppression: strongest first
    let mut order: Vec<usize> = (0..cand.len()).collect();
    order.sort_by(|&a, &b| cand[b].value.total_cmp(&cand[a].value));
    let mut kept: Vec<Peak> = Vec::new();
    for i in order {
        if kept
            .iter()
            .all(|k| (k.t - cand[i].t).abs() >= min_separation)
        {
            kept.push(cand[i]);
        }
    }
    kept.sort_by(|a, b| a.t.total_cmp(&b.t));
    kept
}

/// Trailing moving average over `window` samples (the first samples average what there is), as
/// coop_control's `MovingAverage` (which it uses) computes it in real time.
pub fn moving_average6(x: &[nalgebra::Vector6<f64>], window: usize) -> Vec<nalgebra::Vector6<f64>> {
    let mut ma = coop_control::internal::MovingAverage::<6>::new(window);
    x.iter().map(|v| ma.push(*v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_closed_form() {
        // sin over whole periods: mean 0, std 1/sqrt(2)
        let n = 1000;
        let x: Vec<f64> = (0..n)
            .map(|k| 3.0 + 2.0 * (2.0 * std::f64::consts::PI * k as f64 / 100.0).sin())
            .collect();
        let (m, s) = mean_std(&x);
        assert!((m - 3.0).abs() < 1e-12);
        assert!((s - 2.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((rms(&[3.0, -4.0]) - (12.5f64).sqrt()).abs() < 1e-15);
        assert!(mean_std(&[]).0.is_nan());
    }

    #[test]
    fn peaks_threshold_separation_plateau() {
        let t: Vec<f64> = (0..11).map(|k| k as f64).collect();
        let y = [0.0, 5.0, 0.0, 4.0, 0.0, 1.0, 0.0, 7.0, 7.0, 0.0, 6.0];
        let p = peaks(&t, &y, 2.0, 0.5);
        let times: Vec<f64> = p.iter().map(|p| p.t).collect();
        assert_eq!(times, vec![1.0, 3.0, 7.0, 10.0]);
        // with 2.5 s separation 3.0 goes (5 at 1.0 is stronger), 10.0 stays (3 s from 7.0)
        let p = peaks(&t, &y, 2.0, 2.5);
        let times: Vec<f64> = p.iter().map(|p| p.t).collect();
        assert_eq!(times, vec![1.0, 7.0, 10.0]);
        // with 3.5 s only the two strongest apart
        let p = peaks(&t, &y, 2.0, 3.5);
        let times: Vec<f64> = p.iter().map(|p| p.t).collect();
        assert_eq!(times, vec![1.0, 7.0]);
    }

    #[test]
    fn moving_average_is_trailing() {
        let x: Vec<nalgebra::Vector6<f64>> = (0..10)
            .map(|k| nalgebra::Vector6::repeat(k as f64))
            .collect();
        let y = moving_average6(&x, 4);
        assert_eq!(y[0][0], 0.0);
        assert_eq!(y[1][0], 0.5);
        assert_eq!(y[9][0], (6.0 + 7.0 + 8.0 + 9.0) / 4.0);
    }
}

//! Signal figures of the summaries: trailing moving average, vector standard deviation, settling
//! time, window means.

use nalgebra::Vector3;

/// Trailing moving average over `window` seconds of uniformly sampled vectors.
pub fn moving_average(t: &[f64], x: &[Vector3<f64>], window: f64) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(x.len());
    let mut sum = Vector3::zeros();
    let mut start = 0;
    for i in 0..x.len() {
        sum += x[i];
        while t[i] - t[start] >= window - 1e-9 && start < i {
            sum -= x[start];
            start += 1;
        }
        out.push(sum / (i + 1 - start) as f64);
    }
    out
}

/// Standard deviation of a vector signal: `sqrt(sum over axes of the variance)`.
pub fn vector_std(x: &[Vector3<f64>]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let n = x.len() as f64;
    let mean: Vector3<f64> = x.iter().sum::<Vector3<f64>>() / n;
    (x.iter().map(|v| (v - mean).norm_squared()).sum::<f64>() / n).sqrt()
}

/// First time after which `err(t) <= bound` holds until the end (None if it never settles).
pub fn settling_time(samples: &[(f64, f64)], bound: f64) -> Option<f64> {
    let mut t_in = None;
    for &(t, e) in samples {
        if e <= bound {
            if t_in.is_none() {
                t_in = Some(t);
            }
        } else {
            t_in = None;
        }
    }
    t_in
}

/// Mean of `f` over the samples with t in [a, b] (`None`: no sample there).
pub(crate) fn window_mean<T: Copy>(
    s: &[(f64, T)],
    a: f64,
    b: f64,
    f: impl Fn(T) -> f64,
) -> Option<f64> {
    let v: Vec<f64> = s
        .iter()
        .filter(|(t, _)| *t >= a && *t <= b)
        .map(|(_, x)| f(*x))
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_and_std_on_closed_forms() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.001).collect();
        let x: Vec<Vector3<f64>> = t.iter().map(|_| Vector3::new(1.0, 2.0, 0.0)).collect();
        let m = moving_average(&t, &x, 0.3);
        assert!((m[999] - Vector3::new(1.0, 2.0, 0.0)).norm() < 1e-12);
        // a ramp's trailing 300 ms average lags by 150 ms (window of 300 samples: 0.1495 s)
        let r: Vec<Vector3<f64>> = t.iter().map(|ti| Vector3::new(*ti, 0.0, 0.0)).collect();
        let m = moving_average(&t, &r, 0.3);
        assert!((m[999].x - (0.999 - 0.1495)).abs() < 1e-9, "{}", m[999].x);
        // +-1 square wave on one axis: std 1
        let sq: Vec<Vector3<f64>> = (0..1000)
            .map(|k| Vector3::new(if k % 2 == 0 { 1.0 } else { -1.0 }, 5.0, 0.0))
            .collect();
        assert!((vector_std(&sq) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn settling_time_is_the_last_entry_into_the_band() {
        let s = [(0.0, 5.0), (1.0, 0.4), (2.0, 0.6), (3.0, 0.3), (4.0, 0.2)];
        assert_eq!(settling_time(&s, 0.5), Some(3.0));
        assert_eq!(settling_time(&s[..3], 0.5), None);
    }
}

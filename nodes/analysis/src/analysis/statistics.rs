//! Statistics of vector series in the report's form: per-axis and norm statistics, the means of
//! the two loops, sign reversals, deviations from a path over the window.

use nalgebra::{UnitQuaternion, Vector3, Vector6};

use super::timeline::{Loop, Timeline};
use crate::recording::Nanos;
use crate::schema::{Deviation, LoopMeans, Vec3Stats};
use crate::stats::{mean_std, rms};

/// `[x, y, z]` of a vector.
pub(super) fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// `[w, x, y, z]` of a quaternion (the paper's order).
pub(super) fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Per-axis mean and std, norm mean, std, RMS and maximum (with its time) of a vector series.
pub(super) fn vec3_stats(t: &[f64], v: &[Vector3<f64>]) -> Vec3Stats {
    let comp = |k: usize| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
    let (mx, sx) = mean_std(&comp(0));
    let (my, sy) = mean_std(&comp(1));
    let (mz, sz) = mean_std(&comp(2));
    let norms: Vec<f64> = v.iter().map(|x| x.norm()).collect();
    let (mn, sn) = mean_std(&norms);
    let (imax, nmax) = norms
        .iter()
        .enumerate()
        .fold((0usize, f64::NAN), |acc, (i, &n)| {
            if acc.1.is_nan() || n > acc.1 {
                (i, n)
            } else {
                acc
            }
        });
    Vec3Stats {
        mean: [mx, my, mz],
        std: [sx, sy, sz],
        mean_norm: mn,
        std_norm: sn,
        std_vector: (sx * sx + sy * sy + sz * sz).sqrt(),
        rms_norm: rms(&norms),
        max_norm: nmax,
        t_max_norm: t.get(imax).copied().unwrap_or(f64::NAN),
    }
}

/// Means over the samples of the upper and of the lower loop.
pub(super) fn loop_means(v: &[Vector3<f64>], loops: &[Loop]) -> LoopMeans {
    let mut s = [Vector3::zeros(), Vector3::zeros()];
    let mut n = [0usize, 0usize];
    for (x, l) in v.iter().zip(loops) {
        match l {
            Loop::Upper => {
                s[0] += x;
                n[0] += 1
            }
            Loop::Lower => {
                s[1] += x;
                n[1] += 1
            }
            Loop::Neither => {}
        }
    }
    let m = |k: usize| {
        if n[k] == 0 {
            [f64::NAN; 3]
        } else {
            arr3(&(s[k] / n[k] as f64))
        }
    };
    LoopMeans {
        upper: m(0),
        upper_samples: n[0],
        lower: m(1),
        lower_samples: n[1],
    }
}

/// Linear part (force) of a wrench or twist.
pub(super) fn lin(w: &Vector6<f64>) -> Vector3<f64> {
    w.fixed_rows::<3>(0).into_owned()
}

/// Angular part (torque) of a wrench or twist.
pub(super) fn ang(w: &Vector6<f64>) -> Vector3<f64> {
    w.fixed_rows::<3>(3).into_owned()
}

/// Sign changes of `v` (times of the first sample of the new sign), ignoring |v| < hysteresis.
pub fn reversals(t: &[f64], v: &[f64], hysteresis: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut sign = 0i8;
    for (ti, vi) in t.iter().zip(v) {
        let s = if *vi > hysteresis {
            1
        } else if *vi < -hysteresis {
            -1
        } else {
            0
        };
        if s != 0 {
            if sign != 0 && s != sign {
                out.push(*ti);
            }
            sign = s;
        }
    }
    out
}

/// Deviation statistics of the samples of a difference path inside the window.
pub(super) fn deviation(
    tl: &Timeline,
    window: (f64, f64),
    samples: &[(Nanos, Vector3<f64>)],
) -> Option<Deviation> {
    let sel: Vec<&(Nanos, Vector3<f64>)> = samples
        .iter()
        .filter(|(t, _)| tl.within(window, *t))
        .collect();
    if sel.is_empty() {
        return None;
    }
    let v: Vec<Vector3<f64>> = sel.iter().map(|x| x.1).collect();
    let t: Vec<f64> = sel.iter().map(|x| tl.secs(x.0)).collect();
    let loops: Vec<Loop> = sel.iter().map(|x| tl.loop_of(x.0)).collect();
    let st = vec3_stats(&t, &v);
    Some(Deviation {
        samples: v.len(),
        mean: st.mean,
        rms_norm: st.rms_norm,
        max_norm: st.max_norm,
        t_max: st.t_max_norm,
        loops: loop_means(&v, &loops),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversal_times_with_hysteresis() {
        let t: Vec<f64> = (0..8).map(|k| k as f64).collect();
        let v = [1.0, 0.5, 0.0, -0.001, -1.0, -1.0, 0.002, 1.0];
        assert_eq!(reversals(&t, &v, 0.01), vec![4.0, 7.0]);
    }

    #[test]
    fn loop_means_split() {
        let v = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(3.0, 0.0, 0.0),
            Vector3::new(-2.0, 0.0, 0.0),
        ];
        let l = loop_means(&v, &[Loop::Upper, Loop::Upper, Loop::Lower]);
        assert_eq!(l.upper[0], 2.0);
        assert_eq!(l.lower[0], -2.0);
        assert_eq!((l.upper_samples, l.lower_samples), (2, 1));
    }
}

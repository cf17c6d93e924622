//! The run's time line: the sample period T_s, the trajectory start t_s, the statistics window and
//! the loop of the figure eight a step belongs to.

use nalgebra::Isometry3;

use super::AnalysisConfig;
use crate::errors::AnalysisError;
use crate::params::TeamParams;
use crate::recording::{lookup, Nanos, Recording};

/// Loop of the figure eight a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    Upper,
    Lower,
    Neither,
}

/// A recording on its time line: seconds from t_s, stamp matching within T_s / 2.
pub(super) struct Timeline<'a> {
    pub rec: &'a Recording,
    /// Sample period T_s (s).
    pub ts: f64,
    /// Trajectory start t_s and where it was read.
    pub t0: Nanos,
    pub t0_source: &'static str,
    /// Half a sample period: the tolerance of stamp lookups across topics.
    pub tol: Nanos,
    /// Desired object y at t_s: the centre line between the two loops.
    y0: f64,
    deadband: f64,
}

impl<'a> Timeline<'a> {
    /// T_s from the parameters (else the wrench stamps), t_s from the recording.
    pub fn new(
        rec: &'a Recording,
        params: &TeamParams,
        cfg: &AnalysisConfig,
    ) -> Result<Timeline<'a>, AnalysisError> {
        let ts = params
            .ts
            .or_else(|| rec.sample_period())
            .ok_or_else(|| AnalysisError::Data("cannot tell the sample period".into()))?;
        let tol = ((ts * 0.5) * 1e9) as Nanos;
        let (t0, t0_source) = rec
            .trajectory_start()
            .ok_or_else(|| AnalysisError::Data("empty recording".into()))?;
        let y0 = lookup(&rec.object_desired_pose, t0, i64::MAX)
            .map(|p| p.translation.vector.y)
            .unwrap_or(0.0);
        Ok(Timeline {
            rec,
            ts,
            t0,
            t0_source,
            tol,
            y0,
            deadband: cfg.loop_deadband_m,
        })
    }

    /// Seconds from t_s.
    pub fn secs(&self, t: Nanos) -> f64 {
        (t - self.t0) as f64 * 1e-9
    }

    /// Is stamp `t` inside `window` (s from t_s, both ends included)?
    pub fn within(&self, window: (f64, f64), t: Nanos) -> bool {
        let s = self.secs(t);
        s >= window.0 && s <= window.1
    }

    /// The loop of the desired object path at `t` (outside the dead band around y(t_s)).
    pub fn loop_of(&self, t: Nanos) -> Loop {
        match lookup(&self.rec.object_desired_pose, t, self.tol) {
            Some(p) => {
                let dy = p.translation.vector.y - self.y0;
                if dy > self.deadband {
                    Loop::Upper
                } else if dy < -self.deadband {
                    Loop::Lower
                } else {
                    Loop::Neither
                }
            }
            None => Loop::Neither,
        }
    }

    /// World pose of `platform` at `t` (odometry within T_s / 2).
    pub fn platform_pose(&self, platform: &str, t: Nanos) -> Option<Isometry3<f64>> {
        let s = self.rec.platforms.get(platform)?;
        let i = s.partition_point(|x| x.0 < t);
        [i.wrapping_sub(1), i]
            .iter()
            .filter_map(|&j| s.get(j))
            .filter(|x| (x.0 - t).abs() <= self.tol)
            .min_by_key(|x| (x.0 - t).abs())
            .map(|x| x.1)
    }
}

/// The statistics window and the analysed steps inside it.
pub(super) struct Window {
    /// (start, end), s from t_s.
    pub bounds: (f64, f64),
    /// Last step with a non-zero desired twist (s from t_s).
    pub motion_end: Option<f64>,
    /// Indices of the analysed steps inside the window, their times and loops.
    pub steps: Vec<usize>,
    pub t: Vec<f64>,
    pub loops: Vec<Loop>,
}

/// The window of the configuration, else [0, end of the desired motion]; `t` are the analysed
/// steps' times (s from t_s), `stamps` their stamps.
pub(super) fn statistics_window(
    tl: &Timeline,
    cfg: &AnalysisConfig,
    stamps: &[Nanos],
    t: &[f64],
) -> Result<Window, AnalysisError> {
    let motion_end = tl
        .rec
        .object_desired_twist
        .iter()
        .rev()
        .find(|(_, v)| v.norm() > 1e-9)
        .map(|(t, _)| tl.secs(*t));
    let bounds = cfg.window.unwrap_or_else(|| {
        (
            0.0,
            motion_end.unwrap_or_else(|| t.last().copied().unwrap_or(0.0)),
        )
    });
    let steps: Vec<usize> = (0..t.len())
        .filter(|&k| t[k] >= bounds.0 && t[k] <= bounds.1)
        .collect();
    if steps.is_empty() {
        return Err(AnalysisError::Data(format!(
            "no step in the window [{}, {}] s from t_s",
            bounds.0, bounds.1
        )));
    }
    Ok(Window {
        bounds,
        motion_end,
        t: steps.iter().map(|&k| t[k]).collect(),
        loops: steps.iter().map(|&k| tl.loop_of(stamps[k])).collect(),
        steps,
    })
}

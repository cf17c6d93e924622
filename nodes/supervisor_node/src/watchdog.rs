//! The watchdog of the team's liveness: per input source (every arm's `joint_reference`, every platform's
//! `cmd_vel`, the object trajectory's desired twist, the hardware's `/clock`) the wall time of its last
//! message; a source quiet for longer than the bound (`stale_stop_timeout`) is silent, and the reason text
//! names the silent ones, longest silent first.

use std::time::{Duration, Instant};

/// What the watchdog watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    /// `/{arm}/joint_reference`.
    Arm(usize),
    /// `/{platform}/cmd_vel`.
    Platform(usize),
    /// `/object/desired_twist`.
    Trajectory,
    /// `/clock`: the hardware (the simulator, or the robots' ros2_control) steps.
    Hardware,
}

/// One watched input.
#[derive(Debug, Clone)]
pub struct Source {
    pub kind: SourceKind,
    /// Node/topic name for the reason text, e.g. `arm2 (/arm2/joint_reference)`.
    pub label: String,
    /// Wall time of the last message (the watchdog's start if none yet).
    pub last: Instant,
    /// Step of the last message (-1: none).
    pub last_step: i64,
}

/// Last-arrival times of every input source.
#[derive(Debug, Clone)]
pub struct Watchdog {
    pub sources: Vec<Source>,
    pub bound: Duration,
}

impl Watchdog {
    /// Watches every arm's references, every platform's cmd_vel, the trajectory and the hardware's clock.
    pub fn new(arms: &[String], platforms: &[String], bound: Duration) -> Watchdog {
        let now = Instant::now();
        let mut sources = vec![];
        for (i, a) in arms.iter().enumerate() {
            sources.push(Source {
                kind: SourceKind::Arm(i),
                label: format!("{a} ({})", coop_graph::topics::joint_reference(a)),
                last: now,
                last_step: -1,
            });
        }
        for (j, p) in platforms.iter().enumerate() {
            sources.push(Source {
                kind: SourceKind::Platform(j),
                label: format!("{p} base coordinator ({})", coop_graph::topics::cmd_vel(p)),
                last: now,
                last_step: -1,
            });
        }
        sources.push(Source {
            kind: SourceKind::Trajectory,
            label: format!(
                "object_trajectory ({})",
                coop_graph::topics::OBJECT_DESIRED_TWIST
            ),
            last: now,
            last_step: -1,
        });
        sources.push(Source {
            kind: SourceKind::Hardware,
            label: format!("the hardware ({})", coop_graph::topics::CLOCK),
            last: now,
            last_step: -1,
        });
        Watchdog { sources, bound }
    }

    fn index(&self, kind: SourceKind) -> Option<usize> {
        self.sources.iter().position(|s| s.kind == kind)
    }

    /// A message of `kind` for `step` arrived now.
    pub fn heard(&mut self, kind: SourceKind, step: i64) {
        self.heard_at(kind, step, Instant::now());
    }

    pub fn heard_at(&mut self, kind: SourceKind, step: i64, now: Instant) {
        if let Some(i) = self.index(kind) {
            let s = &mut self.sources[i];
            s.last = now;
            s.last_step = s.last_step.max(step);
        }
    }

    /// Restarts every clock (e.g. at RUNNING or a resume: silence is counted from there).
    pub fn reset(&mut self, now: Instant) {
        for s in &mut self.sources {
            s.last = now;
        }
    }

    /// The supervisor itself did not run for `d` (starved by the OS: its inputs could not be heard): every
    /// silence is shortened by that much, so that a stalled machine is not taken for silent nodes.
    pub fn shift(&mut self, d: Duration, now: Instant) {
        for s in &mut self.sources {
            s.last = (s.last + d).min(now);
        }
    }

    /// Sources silent for longer than the bound at `now`, longest silent first: (index, silence).
    pub fn silent(&self, now: Instant) -> Vec<(usize, Duration)> {
        let mut v: Vec<(usize, Duration)> = self
            .sources
            .iter()
            .enumerate()
            .map(|(i, s)| (i, now.saturating_duration_since(s.last)))
            .filter(|(_, d)| *d > self.bound)
            .collect();
        v.sort_by_key(|b| std::cmp::Reverse(b.1));
        v
    }

    /// Whether the source `kind` is silent at `now` (quiet for longer than the bound; false for a kind not
    /// watched).
    pub fn is_silent(&self, kind: SourceKind, now: Instant) -> bool {
        self.index(kind)
            .is_some_and(|i| now.saturating_duration_since(self.sources[i].last) > self.bound)
    }

    /// Whether any source is silent (allocation free: the per-step check).
    pub fn any_silent(&self, now: Instant) -> bool {
        self.sources
            .iter()
            .any(|s| now.saturating_duration_since(s.last) > self.bound)
    }

    /// The longest silence at step `k` (steps of `ts` s): wall seconds since the longest silent source
    /// was heard and the simulated seconds since its last step; None if no source is silent.
    pub fn longest_silence(&self, k: u64, ts: f64, now: Instant) -> Option<(f64, f64)> {
        self.silent(now).first().map(|&(i, d)| {
            let steps = (k as i64 - self.sources[i].last_step).max(0);
            (d.as_secs_f64(), steps as f64 * ts)
        })
    }

    /// The reason text for silent sources (None if none is silent). Once one source is silent, every source
    /// quiet for more than half the bound is named with it, longest silent first: nodes that fall silent
    /// together (a dead arm and the coordinator that waits for its pose) are checked a few milliseconds
    /// apart, and the first over the bound is not always the cause.
    pub fn reason(&self, now: Instant) -> Option<(String, Vec<SourceKind>)> {
        if !self.any_silent(now) {
            return None;
        }
        let mut silent: Vec<(usize, Duration)> = self
            .sources
            .iter()
            .enumerate()
            .map(|(i, s)| (i, now.saturating_duration_since(s.last)))
            .filter(|(_, d)| *d > self.bound / 2)
            .collect();
        silent.sort_by_key(|b| std::cmp::Reverse(b.1));
        let parts: Vec<String> = silent
            .iter()
            .map(|(i, d)| {
                let s = &self.sources[*i];
                format!(
                    "{} silent for {:.3} s (last step {})",
                    s.label,
                    d.as_secs_f64(),
                    s.last_step
                )
            })
            .collect();
        Some((
            format!(
                "stale inputs (stale_stop_timeout {} s): {}",
                self.bound.as_secs_f64(),
                parts.join("; ")
            ),
            silent.iter().map(|(i, _)| self.sources[*i].kind).collect(),
        ))
    }
}

/// The arms among the sources `kinds` (those a stale stop flags as faulty).
pub fn arms_of(kinds: &[SourceKind]) -> Vec<usize> {
    kinds
        .iter()
        .filter_map(|s| match s {
            SourceKind::Arm(i) => Some(*i),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_silent_source_is_named_first() {
        let arms = vec!["arm1".to_string(), "arm2".to_string()];
        let pl = vec!["platform1".to_string()];
        let t0 = Instant::now();
        let mut w = Watchdog::new(&arms, &pl, Duration::from_millis(500));
        w.reset(t0);
        let now = t0 + Duration::from_millis(2000);
        w.heard_at(SourceKind::Arm(0), 10, now);
        w.heard_at(SourceKind::Trajectory, 11, now);
        w.heard_at(SourceKind::Platform(0), 9, t0 + Duration::from_millis(1000));
        w.heard_at(SourceKind::Hardware, 11, now);
        let (reason, kinds) = w.reason(now).expect("silent");
        assert_eq!(kinds, vec![SourceKind::Arm(1), SourceKind::Platform(0)]);
        assert!(
            reason.contains("arm2 (/arm2/joint_reference) silent for 2.000 s"),
            "{reason}"
        );
        assert!(reason.contains("platform1 base coordinator"), "{reason}");
        assert!(!reason.contains("arm1 ("), "{reason}");
        w.heard_at(SourceKind::Arm(1), 12, now);
        w.heard_at(SourceKind::Platform(0), 12, now);
        assert!(w.reason(now).is_none());
    }

    #[test]
    fn sources_quiet_for_more_than_half_the_bound_are_named_with_the_first_silent_one() {
        let arms = vec!["arm1".to_string(), "arm2".to_string()];
        let pl = vec!["platform1".to_string()];
        let t0 = Instant::now();
        let mut w = Watchdog::new(&arms, &pl, Duration::from_millis(500));
        let now = t0 + Duration::from_millis(1000);
        w.reset(now);
        // the coordinator waited for arm2's pose: it went quiet 60 ms before arm2's silence is over the bound
        w.heard_at(SourceKind::Platform(0), 9, now - Duration::from_millis(510));
        w.heard_at(SourceKind::Arm(1), 9, now - Duration::from_millis(450));
        let (reason, kinds) = w.reason(now).expect("silent");
        assert_eq!(kinds, vec![SourceKind::Platform(0), SourceKind::Arm(1)]);
        assert!(
            reason.contains("arm2 (/arm2/joint_reference) silent for 0.450 s"),
            "{reason}"
        );
        // nobody over the bound: nothing to say
        let mut w = Watchdog::new(&arms, &pl, Duration::from_millis(500));
        w.reset(now);
        w.heard_at(SourceKind::Arm(1), 9, now - Duration::from_millis(450));
        assert!(w.reason(now).is_none());
    }
}

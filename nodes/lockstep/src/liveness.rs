//! Liveness of the team status and of a node's inputs (protocol: "Team status"), the fail-safe rule:
//!
//! - the owner of `/team/status` publishes it on every change and again every [`STATUS_PERIOD`] (wall
//!   clock), so that silence means the owner is gone;
//! - a node that has heard a source once and then hears nothing from it for its `silence_timeout` treats
//!   the team as STOPPED: the base coordinators bring their `cmd_vel` to zero themselves, the object
//!   trajectory decelerates to rest. A silent supervisor (or hardware) stops the team.
//!
//! The bound depends on the mode ([`default_silence_timeout`]): in realtime it is short, like
//! ros2_control's mobile-base controllers' 0.5 s command timeout; in lockstep a step may take long on a
//! loaded machine (the world waits for its inputs), so the bound is one a loaded machine does not trip.

use std::time::{Duration, Instant};

use crate::Mode;

/// The status owner republishes `/team/status` this often (wall clock) while it lives.
pub const STATUS_PERIOD: Duration = Duration::from_millis(50);

/// Realtime: a source silent this long (wall) stops the team (6 status periods; 300 cycles at 1 kHz). With
/// the controlled stop's 0.1 s at the paper's speed every cmd_vel is zero within 0.5 s after a node died.
/// 0.25 s was tried: the process shape on a loaded 2-core machine stalls a live arm that long right after
/// the start, and the team was stopped for nothing.
pub const REALTIME_SILENCE_TIMEOUT: Duration = Duration::from_millis(300);

/// Lockstep: a source silent this long (wall) stops the team: the former `stale_stop_timeout` default, long
/// enough for a lockstep step that a loaded machine delays (an assumed bound, not a measured stall).
pub const LOCKSTEP_SILENCE_TIMEOUT: Duration = Duration::from_secs(5);

/// The silence bound of `mode` (parameter value 0 of a node's `silence_timeout` means this).
///
/// ```
/// use coop_lockstep::{liveness::default_silence_timeout, Mode};
/// assert_eq!(default_silence_timeout(Mode::Realtime).as_millis(), 300);
/// assert_eq!(default_silence_timeout(Mode::Lockstep).as_secs(), 5);
/// ```
pub fn default_silence_timeout(mode: Mode) -> Duration {
    match mode {
        Mode::Realtime => REALTIME_SILENCE_TIMEOUT,
        Mode::Lockstep => LOCKSTEP_SILENCE_TIMEOUT,
    }
}

/// The bound a node uses: `seconds` (its `silence_timeout` parameter) if positive, else the mode's.
pub fn silence_timeout(mode: Mode, seconds: f64) -> Duration {
    if seconds > 0.0 && seconds.is_finite() {
        Duration::from_secs_f64(seconds)
    } else {
        default_silence_timeout(mode)
    }
}

/// When a source was last heard; silent once heard and then quiet for longer than the bound.
///
/// ```
/// use std::time::{Duration, Instant};
/// use coop_lockstep::liveness::Liveness;
/// let t0 = Instant::now();
/// let mut l = Liveness::new(Duration::from_millis(300));
/// assert_eq!(l.silent_for(t0 + Duration::from_secs(9)), None); // never heard: not armed
/// l.heard(t0);
/// assert_eq!(l.silent_for(t0 + Duration::from_millis(300)), None);
/// assert_eq!(l.silent_for(t0 + Duration::from_millis(301)), Some(Duration::from_millis(301)));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Liveness {
    last: Option<Instant>,
    timeout: Duration,
}

impl Liveness {
    pub fn new(timeout: Duration) -> Liveness {
        Liveness {
            last: None,
            timeout,
        }
    }

    /// The source was heard at `now`.
    pub fn heard(&mut self, now: Instant) {
        self.last = Some(now);
    }

    /// The bound.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// When the source was last heard (None: never).
    pub fn last(&self) -> Option<Instant> {
        self.last
    }

    /// How long the source has been quiet at `now`, if it was heard once and is quiet for longer than
    /// the bound.
    pub fn silent_for(&self, now: Instant) -> Option<Duration> {
        let d = now.saturating_duration_since(self.last?);
        (d > self.timeout).then_some(d)
    }

    /// The wall time at which the source becomes silent if it is not heard again (None: never heard).
    pub fn deadline(&self) -> Option<Instant> {
        self.last.map(|l| l + self.timeout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_positive_parameter_wins_and_zero_means_the_modes_bound() {
        assert_eq!(
            silence_timeout(Mode::Realtime, 0.0),
            REALTIME_SILENCE_TIMEOUT
        );
        assert_eq!(
            silence_timeout(Mode::Lockstep, 0.0),
            LOCKSTEP_SILENCE_TIMEOUT
        );
        assert_eq!(
            silence_timeout(Mode::Lockstep, 0.25),
            Duration::from_millis(250)
        );
        assert_eq!(
            silence_timeout(Mode::Realtime, f64::NAN),
            REALTIME_SILENCE_TIMEOUT
        );
    }

    #[test]
    fn hearing_again_restarts_the_silence_and_the_deadline() {
        let t0 = Instant::now();
        let mut l = Liveness::new(Duration::from_millis(100));
        assert_eq!(l.deadline(), None);
        l.heard(t0);
        assert_eq!(l.deadline(), Some(t0 + Duration::from_millis(100)));
        assert!(l.silent_for(t0 + Duration::from_millis(150)).is_some());
        l.heard(t0 + Duration::from_millis(150));
        assert_eq!(l.silent_for(t0 + Duration::from_millis(200)), None);
        // a clock that went backwards never counts as silence
        assert_eq!(l.silent_for(t0), None);
    }

    #[test]
    fn the_realtime_bound_is_within_ros2_controls_command_timeout() {
        assert!(REALTIME_SILENCE_TIMEOUT < Duration::from_millis(500));
        assert!(REALTIME_SILENCE_TIMEOUT >= 4 * STATUS_PERIOD);
    }
}

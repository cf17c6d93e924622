//! Time: wall clock, or simulated time from /clock (rosgraph_msgs/msg/Clock) when the
//! node's `use_sim_time` is true. ros2-client's own sim-time reader subscribes with the
//! wrong type (builtin_interfaces/Time), so the runtime subscribes itself.

use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::Arc;

use crate::params::ParamCell;

/// Simulated time of a container, fed by its /clock subscription.
#[derive(Default)]
pub(crate) struct SimTime {
    pub(crate) nanos: AtomicI64,
    pub(crate) received: AtomicBool,
}

impl SimTime {
    pub(crate) fn set(&self, nanos: i64) {
        self.nanos.store(nanos, Ordering::Release);
        self.received.store(true, Ordering::Release);
    }
}

/// Nanoseconds since the Unix epoch on the system clock.
pub fn wall_nanos() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0)
}

/// Splits nanoseconds into builtin_interfaces/Time (sec, nanosec).
pub fn to_sec_nanosec(nanos: i64) -> (i32, u32) {
    let sec = nanos.div_euclid(1_000_000_000);
    let ns = nanos.rem_euclid(1_000_000_000);
    (sec as i32, ns as u32)
}

/// builtin_interfaces/Time (sec, nanosec) to nanoseconds.
pub fn from_sec_nanosec(sec: i32, nanosec: u32) -> i64 {
    sec as i64 * 1_000_000_000 + nanosec as i64
}

/// A node's clock: sim time when `use_sim_time` is true (0 until the first /clock), else
/// wall time. `now_nanos` is lock-free and allocation-free.
#[derive(Clone)]
pub struct Clock {
    pub(crate) use_sim: ParamCell<bool>,
    pub(crate) sim: Arc<SimTime>,
}

impl Clock {
    /// Current time in nanoseconds since the epoch (sim or wall).
    pub fn now_nanos(&self) -> i64 {
        if self.use_sim.get() {
            self.sim.nanos.load(Ordering::Acquire)
        } else {
            wall_nanos()
        }
    }
    /// Current time as (sec, nanosec).
    pub fn now(&self) -> (i32, u32) {
        to_sec_nanosec(self.now_nanos())
    }
    /// Current time in seconds.
    pub fn now_secs(&self) -> f64 {
        self.now_nanos() as f64 * 1e-9
    }
    /// Does this clock follow /clock?
    pub fn is_sim(&self) -> bool {
        self.use_sim.get()
    }
    /// Has any /clock message arrived (meaningful in sim mode)?
    pub fn sim_started(&self) -> bool {
        self.sim.received.load(Ordering::Acquire)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sec_nanosec_roundtrip() {
        assert_eq!(to_sec_nanosec(1_500_000_000), (1, 500_000_000));
        assert_eq!(to_sec_nanosec(-1), (-1, 999_999_999));
        assert_eq!(from_sec_nanosec(-1, 999_999_999), -1);
        assert_eq!(from_sec_nanosec(3, 7), 3_000_000_007);
        assert!(wall_nanos() > 1_600_000_000_000_000_000);
    }
}

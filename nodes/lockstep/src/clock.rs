//! Step <-> stamp (protocol: "Step and stamp"): step `k` is the simulated time `t_k = k Ts`; a stamp maps
//! back to its step by rounding, `k = round(ns / Ts_ns)`, so a stamp off the grid by less than half a step
//! still maps to its step.

use coop_msgs::builtin_interfaces::Time;

/// The sample time `Ts` in integer nanoseconds, and the maps between steps and stamps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepClock {
    ts_ns: i64,
}

impl StepClock {
    /// From the parameter `ts` in seconds, rounded to 1 ns (at least 1 ns).
    pub fn from_secs(ts: f64) -> StepClock {
        StepClock {
            ts_ns: (ts * 1e9).round().max(1.0) as i64,
        }
    }

    /// From `Ts` in nanoseconds (at least 1 ns).
    pub const fn from_nanos(ts_ns: i64) -> StepClock {
        StepClock {
            ts_ns: if ts_ns < 1 { 1 } else { ts_ns },
        }
    }

    /// `Ts` in nanoseconds.
    pub const fn ts_ns(self) -> i64 {
        self.ts_ns
    }

    /// Step of a stamp of `ns` nanoseconds: `round(ns / Ts_ns)` (halves round up), exact in `i128`.
    pub fn step_of_nanos(self, ns: i64) -> i64 {
        let t = self.ts_ns as i128;
        (ns as i128 + t / 2).div_euclid(t) as i64
    }

    /// Step of a stamp `(sec, nanosec)`.
    pub fn step_of(self, sec: i32, nanosec: u32) -> i64 {
        self.step_of_nanos(sec as i64 * 1_000_000_000 + nanosec as i64)
    }

    /// Step of a `builtin_interfaces/msg/Time` stamp.
    pub fn step_of_time(self, t: &Time) -> i64 {
        self.step_of_nanos(t.to_nanos())
    }

    /// `t_k` of step `k` in nanoseconds: `k Ts_ns` (saturating).
    pub fn stamp_nanos(self, k: i64) -> i64 {
        k.saturating_mul(self.ts_ns)
    }

    /// Stamp of step `k`: `t_k = k Ts`.
    pub fn stamp_of(self, k: i64) -> Time {
        Time::from_nanos(self.stamp_nanos(k))
    }

    /// Is a stamp of `ns` nanoseconds exactly on the step grid (a multiple of `Ts_ns`)?
    pub fn on_grid(self, ns: i64) -> bool {
        ns.rem_euclid(self.ts_ns) == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: StepClock = StepClock::from_nanos(1_000_000);

    #[test]
    fn ts_rounds_to_whole_nanoseconds() {
        assert_eq!(StepClock::from_secs(0.001), MS);
        assert_eq!(StepClock::from_secs(0.001).ts_ns(), 1_000_000);
        assert_eq!(StepClock::from_secs(1e-5).ts_ns(), 10_000);
        assert_eq!(StepClock::from_secs(0.0).ts_ns(), 1);
        assert_eq!(StepClock::from_nanos(0).ts_ns(), 1);
    }

    #[test]
    fn stamps_round_trip() {
        for k in [0i64, 1, 999, 1000, 1500, 123_456_789] {
            let t = MS.stamp_of(k);
            assert_eq!(MS.step_of_time(&t), k);
            assert_eq!(MS.step_of(t.sec, t.nanosec), k);
            assert_eq!(MS.step_of_nanos(MS.stamp_nanos(k)), k);
            assert!(MS.on_grid(MS.stamp_nanos(k)));
        }
        assert_eq!(
            MS.stamp_of(1500),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(MS.step_of(2, 0), 2000);
    }

    #[test]
    fn off_grid_stamps_round_to_the_nearest_step() {
        // +-0.4 step maps to the step
        assert_eq!(MS.step_of_nanos(5_000_000 + 400_000), 5);
        assert_eq!(MS.step_of_nanos(5_000_000 - 400_000), 5);
        assert!(!MS.on_grid(5_000_000 + 400_000));
        // half a step rounds up
        assert_eq!(MS.step_of(0, 1_499_999), 1);
        assert_eq!(MS.step_of(0, 1_500_000), 2);
        // negative stamps round the same way (floor of ns / Ts + 1/2)
        assert_eq!(MS.step_of_nanos(-400_000), 0);
        assert_eq!(MS.step_of_nanos(-600_000), -1);
        assert_eq!(
            MS.stamp_of(-1),
            Time {
                sec: -1,
                nanosec: 999_000_000
            }
        );
    }

    #[test]
    fn no_overflow_at_the_ends_of_the_range() {
        assert_eq!(MS.stamp_nanos(i64::MAX), i64::MAX);
        assert_eq!(MS.step_of_nanos(i64::MAX), i64::MAX / 1_000_000 + 1);
        assert_eq!(MS.step_of(i32::MAX, 999_999_999), 2_147_483_648_000);
    }
}

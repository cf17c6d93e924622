//! `builtin_interfaces`: Time and Duration.

use crate::macros::ros_message;

ros_message! {
    /// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch (or sim start).
    pub struct Time ("builtin_interfaces/msg/Time",
        include_str!("../interfaces/builtin_interfaces/msg/Time.msg"), derive_default) {
        pub sec: i32 = "int32",
        pub nanosec: u32 = "uint32",
    }
}

ros_message! {
    /// `builtin_interfaces/msg/Duration`.
    pub struct Duration ("builtin_interfaces/msg/Duration",
        include_str!("../interfaces/builtin_interfaces/msg/Duration.msg"), derive_default) {
        pub sec: i32 = "int32",
        pub nanosec: u32 = "uint32",
    }
}

fn split_nanos(ns: i64) -> (i32, u32) {
    let sec = ns.div_euclid(1_000_000_000);
    let nanosec = ns.rem_euclid(1_000_000_000) as u32;
    (sec.clamp(i32::MIN as i64, i32::MAX as i64) as i32, nanosec)
}

impl Time {
    /// From nanoseconds (negative allowed: `nanosec` stays in `0..1e9`, as rclcpp does).
    pub fn from_nanos(ns: i64) -> Self {
        let (sec, nanosec) = split_nanos(ns);
        Self { sec, nanosec }
    }
    /// Total nanoseconds.
    pub fn to_nanos(&self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
    /// Seconds as `f64`.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

impl Duration {
    /// From nanoseconds.
    pub fn from_nanos(ns: i64) -> Self {
        let (sec, nanosec) = split_nanos(ns);
        Self { sec, nanosec }
    }
    /// Total nanoseconds.
    pub fn to_nanos(&self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
    /// Seconds as `f64`.
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nanos_round_trip() {
        for ns in [
            0i64,
            1,
            999_999_999,
            1_000_000_000,
            1_234_567_890_123,
            -1,
            -1_500_000_000,
        ] {
            let t = Time::from_nanos(ns);
            assert!(t.nanosec < 1_000_000_000);
            assert_eq!(t.to_nanos(), ns);
            assert_eq!(Duration::from_nanos(ns).to_nanos(), ns);
        }
        assert_eq!(
            Time::from_nanos(-1),
            Time {
                sec: -1,
                nanosec: 999_999_999
            }
        );
        assert_eq!(Time::from_nanos(1_500_000_000).as_secs_f64(), 1.5);
    }
}

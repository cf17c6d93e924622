//! Explicit QoS presets (ros2-client's defaults are not ROS 2's: its reader default is
//! best-effort depth 1).

pub use ros2_client::qos::{Durability, History, Reliability, WhenFull};
pub use ros2_client::QosProfile;

/// Sensor data (rclcpp `SensorDataQoS` with depth 5): best effort, keep last 5, volatile.
pub fn sensor_data() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 5 })
}

/// Reliable state (rclcpp default `QoS(10)`): reliable, keep last 10, volatile.
pub fn reliable_state() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Latched description (robot_description style): reliable, transient local, keep last 1.
pub fn latched() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// /clock (rclcpp `ClockQoS`): best effort, keep last 1, volatile. rclpy's time source
/// subscribes best effort too.
pub fn clock() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

/// Services (rmw `qos_profile_services_default`): reliable, keep last 10, volatile.
pub fn services() -> QosProfile {
    reliable_state()
}

/// Samples a reliable writer keeps for a late joiner that asks for them ([`offered`]).
pub const WRITER_HISTORY: usize = 64;

/// What a publisher created with `q` offers on DDS: a reliable profile is offered as transient
/// local keeping at least [`WRITER_HISTORY`] samples, so a late joiner that asks for the history (a
/// recorder started beside a lockstep team: the hardware holds step 0 until the recorder holds every
/// topic from its first message) gets what was written before it matched. A volatile reader, such as
/// every node of ours, gets no history (DDS 1.4 2.2.3.4; rustdds patch 0011) and matches the offer
/// as before; a latched reader (depth 1) keeps the newest. Best-effort profiles are offered as they
/// are (no history without acknowledgements). Only the DDS offer changes: the in-memory delivery
/// follows `q`.
pub fn offered(q: &QosProfile) -> QosProfile {
    if !matches!(q.reliability, Reliability::Reliable { .. }) {
        return q.clone();
    }
    let history = match q.history {
        History::KeepLast { depth } => History::KeepLast {
            depth: depth.max(WRITER_HISTORY),
        },
        History::KeepAll => History::KeepAll,
    };
    q.clone()
        .durability(Durability::TransientLocal)
        .history(history)
}

/// Queue depth a profile asks for (KeepAll: 1000).
pub fn depth(q: &QosProfile) -> usize {
    match q.history {
        History::KeepLast { depth } => depth.max(1),
        History::KeepAll => 1000,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reliable_profiles_are_offered_with_a_history_and_best_effort_ones_as_they_are() {
        let o = offered(&reliable_state());
        assert_eq!(o.durability, Durability::TransientLocal);
        assert_eq!(
            o.history,
            History::KeepLast {
                depth: WRITER_HISTORY
            }
        );
        assert_eq!(o.reliability, reliable_state().reliability);
        let l = offered(&latched());
        assert_eq!(l.durability, Durability::TransientLocal);
        assert_eq!(depth(&l), WRITER_HISTORY);
        let deep = reliable_state().history(History::KeepLast { depth: 500 });
        assert_eq!(depth(&offered(&deep)), 500);
        assert_eq!(offered(&sensor_data()), sensor_data());
        assert_eq!(offered(&clock()), clock());
    }
}

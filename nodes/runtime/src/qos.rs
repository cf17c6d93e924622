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

/// Queue depth a profile asks for (KeepAll: 1000).
pub fn depth(q: &QosProfile) -> usize {
    match q.history {
        History::KeepLast { depth } => depth.max(1),
        History::KeepAll => 1000,
    }
}

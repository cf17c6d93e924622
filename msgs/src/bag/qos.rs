//! QoS profiles as rosbag2 (Jazzy, metadata version 9) stores them: `offered_qos_profiles`,
//! a YAML list in the MCAP channel metadata (a string) and in `metadata.yaml` (structured).

use serde::{Deserialize, Serialize};

use super::yaml::{quote, Yaml};

/// `rmw_time_t` as rosbag2 writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosTime {
    pub sec: u64,
    pub nsec: u64,
}

impl QosTime {
    /// `RMW_DURATION_INFINITE`, what Fast DDS reports for an unset deadline/lifespan/lease.
    pub const INFINITE: QosTime = QosTime {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };
}

/// One offered QoS profile (rosbag2's `Rosbag2QoS`, version 9 spelling of the enums:
/// history `keep_last`/`keep_all`, reliability `reliable`/`best_effort`, durability
/// `volatile`/`transient_local`, liveliness `automatic`/`manual_by_topic`, or `system_default`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosProfile {
    pub history: String,
    pub depth: u32,
    pub reliability: String,
    pub durability: String,
    pub deadline: QosTime,
    pub lifespan: QosTime,
    pub liveliness: String,
    pub liveliness_lease_duration: QosTime,
    pub avoid_ros_namespace_conventions: bool,
}

impl QosProfile {
    /// Reliable, volatile, keep last `depth`, durations infinite (rclcpp's default publisher).
    pub fn reliable(depth: u32) -> Self {
        Self {
            history: "keep_last".into(),
            depth,
            reliability: "reliable".into(),
            durability: "volatile".into(),
            deadline: QosTime::INFINITE,
            lifespan: QosTime::INFINITE,
            liveliness: "automatic".into(),
            liveliness_lease_duration: QosTime::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }

    /// Best effort, volatile, keep last `depth` (sensor data).
    pub fn best_effort(depth: u32) -> Self {
        Self {
            reliability: "best_effort".into(),
            ..Self::reliable(depth)
        }
    }

    /// The same with transient-local durability (latched, e.g. `/tf_static`).
    pub fn transient_local(mut self) -> Self {
        self.durability = "transient_local".into();
        self
    }

    fn check(&self) -> Result<(), String> {
        let one_of = |what: &str, v: &str, ok: &[&str]| -> Result<(), String> {
            if ok.contains(&v) {
                Ok(())
            } else {
                Err(format!("{what} `{v}` is not one of {ok:?}"))
            }
        };
        one_of(
            "history",
            &self.history,
            &["keep_last", "keep_all", "system_default", "unknown"],
        )?;
        one_of(
            "reliability",
            &self.reliability,
            &[
                "reliable",
                "best_effort",
                "system_default",
                "best_available",
                "unknown",
            ],
        )?;
        one_of(
            "durability",
            &self.durability,
            &[
                "volatile",
                "transient_local",
                "system_default",
                "best_available",
                "unknown",
            ],
        )?;
        one_of(
            "liveliness",
            &self.liveliness,
            &[
                "automatic",
                "manual_by_topic",
                "system_default",
                "best_available",
                "unknown",
            ],
        )
    }

    pub(crate) fn emit(&self, y: &mut Yaml) {
        let t = |y: &mut Yaml, k: &str, v: &QosTime| {
            y.open(k);
            y.scalar("sec", &v.sec.to_string());
            y.scalar("nsec", &v.nsec.to_string());
            y.close();
        };
        y.scalar("history", &quote(&self.history));
        y.scalar("depth", &self.depth.to_string());
        y.scalar("reliability", &quote(&self.reliability));
        y.scalar("durability", &quote(&self.durability));
        t(y, "deadline", &self.deadline);
        t(y, "lifespan", &self.lifespan);
        y.scalar("liveliness", &quote(&self.liveliness));
        t(
            y,
            "liveliness_lease_duration",
            &self.liveliness_lease_duration,
        );
        y.scalar(
            "avoid_ros_namespace_conventions",
            if self.avoid_ros_namespace_conventions {
                "true"
            } else {
                "false"
            },
        );
    }
}

/// The YAML list rosbag2 stores as the channel metadata `offered_qos_profiles`
/// (`serialize_rclcpp_qos_vector`; an empty list is `[]`).
pub fn qos_profiles_to_yaml(profiles: &[QosProfile]) -> String {
    if profiles.is_empty() {
        return "[]".into();
    }
    let mut y = Yaml::new(0);
    for p in profiles {
        y.list_item();
        p.emit(&mut y);
        y.end_item();
    }
    let mut s = y.finish();
    while s.ends_with('\n') {
        s.pop();
    }
    s
}

/// Parses an `offered_qos_profiles` YAML string (an empty string means none).
pub fn qos_profiles_from_yaml(text: &str) -> Result<Vec<QosProfile>, String> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    let v: Vec<QosProfile> = serde_yaml::from_str(text).map_err(|e| e.to_string())?;
    for (i, p) in v.iter().enumerate() {
        p.check().map_err(|e| format!("profile {i}: {e}"))?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_round_trip_and_spelling() {
        let ps = vec![
            QosProfile::reliable(10),
            QosProfile::best_effort(1).transient_local(),
        ];
        let y = qos_profiles_to_yaml(&ps);
        assert!(y.starts_with("- history: keep_last\n  depth: 10\n  reliability: reliable\n"));
        assert!(y.contains("  deadline:\n    sec: 9223372036\n    nsec: 854775807\n"));
        assert!(y.ends_with("avoid_ros_namespace_conventions: false"));
        assert_eq!(qos_profiles_from_yaml(&y).unwrap(), ps);
        assert_eq!(qos_profiles_to_yaml(&[]), "[]");
        assert!(qos_profiles_from_yaml("").unwrap().is_empty());
        let bad = y.replacen("reliable", "reliabl", 1);
        assert!(qos_profiles_from_yaml(&bad)
            .unwrap_err()
            .contains("reliability `reliabl`"));
        assert!(qos_profiles_from_yaml("- history: [").is_err());
    }
}

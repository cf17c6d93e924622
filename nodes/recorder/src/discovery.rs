//! What DDS discovery tells the recorder: ROS topic and type names of remote writers, the
//! QoS they offer (as rosbag2 stores it) and the reader QoS that matches all of them.

use coop_msgs::bag::{QosProfile as BagQos, QosTime};
use ros2_client::dds::rustdds::discovery::DiscoveredWriterData;
use ros2_client::dds::rustdds::policy::{Durability, History, Liveliness, Reliability};
use ros2_client::dds::rustdds::{self, QosPolicies, QosPolicyBuilder};

/// `rt/arm1/wrench` -> `/arm1/wrench`; None for non-topic DDS names (services `rq/`/`rr/`,
/// `ros_discovery_info`, ...).
pub fn ros_topic_name(dds_name: &str) -> Option<String> {
    let rest = dds_name.strip_prefix("rt/")?;
    if rest.is_empty() {
        return None;
    }
    Some(format!("/{rest}"))
}

/// `/arm1/wrench` -> `rt/arm1/wrench`.
pub fn dds_topic_name(ros_name: &str) -> String {
    format!("rt{ros_name}")
}

/// `geometry_msgs::msg::dds_::WrenchStamped_` -> `geometry_msgs/msg/WrenchStamped`.
pub fn ros_type_name(dds_type: &str) -> Option<String> {
    let parts: Vec<&str> = dds_type.split("::").collect();
    match parts.as_slice() {
        [pkg, "msg", "dds_", ty] if !pkg.is_empty() && ty.len() > 1 && ty.ends_with('_') => {
            Some(format!("{pkg}/msg/{}", &ty[..ty.len() - 1]))
        }
        _ => None,
    }
}

/// The QoS one discovered writer offers, in rosbag2's spelling. Discovery carries no
/// history, so (like rosbag2 for discovered publishers) history is `unknown`, depth 0.
pub fn offered_profile(w: &DiscoveredWriterData) -> BagQos {
    profile_of_qos(&w.publication_topic_data.qos())
}

/// A writer's QoS policies in rosbag2's spelling (history `keep_last`/`keep_all` with its depth
/// when the policies have one, else `unknown`, depth 0).
pub fn profile_of_qos(q: &QosPolicies) -> BagQos {
    let time = |d: Option<rustdds::Duration>| -> QosTime {
        match d {
            None => QosTime::INFINITE,
            Some(d) => duration_to_qos(d),
        }
    };
    let reliability = match q.reliability() {
        Some(Reliability::Reliable { .. }) => "reliable",
        // DDS default for a writer without the parameter is reliable
        None => "reliable",
        Some(Reliability::BestEffort) => "best_effort",
    };
    let durability = match q.durability() {
        Some(Durability::TransientLocal) => "transient_local",
        Some(Durability::Volatile) | None => "volatile",
        // transient/persistent offer at least transient-local
        Some(_) => "transient_local",
    };
    let (liveliness, lease) = match q.liveliness() {
        None => ("automatic", QosTime::INFINITE),
        Some(Liveliness::Automatic { lease_duration }) => {
            ("automatic", duration_to_qos(lease_duration))
        }
        Some(Liveliness::ManualByTopic { lease_duration }) => {
            ("manual_by_topic", duration_to_qos(lease_duration))
        }
        Some(Liveliness::ManualByParticipant { lease_duration }) => {
            ("unknown", duration_to_qos(lease_duration))
        }
    };
    let (history, depth) = match q.history() {
        Some(History::KeepLast { depth }) => ("keep_last", depth.max(0) as u32),
        Some(History::KeepAll) => ("keep_all", 0),
        None => ("unknown", 0),
    };
    BagQos {
        history: history.into(),
        depth,
        reliability: reliability.into(),
        durability: durability.into(),
        deadline: time(q.deadline().map(|d| d.0)),
        lifespan: time(q.lifespan().map(|l| l.duration)),
        liveliness: liveliness.into(),
        liveliness_lease_duration: lease,
        avoid_ros_namespace_conventions: false,
    }
}

fn duration_to_qos(d: rustdds::Duration) -> QosTime {
    let ns = d.to_nanoseconds();
    // rustdds' infinite (0x7fffffff s) and anything beyond i64 ns is RMW_DURATION_INFINITE
    if d == rustdds::Duration::INFINITE || !(0..9_223_372_036_000_000_000).contains(&ns) {
        return QosTime::INFINITE;
    }
    QosTime {
        sec: (ns / 1_000_000_000) as u64,
        nsec: (ns % 1_000_000_000) as u64,
    }
}

/// The reader QoS the recorder asks for, as rosbag2 adapts its request to the offers:
/// reliable if every publisher offers reliable (else best effort), transient local if every
/// publisher offers it (else volatile), so it matches every publisher discovered so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReaderQos {
    pub reliable: bool,
    pub transient_local: bool,
    pub depth: i32,
}

impl ReaderQos {
    /// `best_effort`: never ask for reliable (the publishers then never wait for the
    /// recorder's acknowledgements).
    pub fn for_offers(offers: &[BagQos], depth: i32, best_effort: bool) -> ReaderQos {
        ReaderQos {
            reliable: !best_effort
                && !offers.is_empty()
                && offers.iter().all(|q| q.reliability == "reliable"),
            transient_local: !offers.is_empty()
                && offers.iter().all(|q| q.durability == "transient_local"),
            depth,
        }
    }

    /// Whether a writer offering `q` matches a reader asking for `self`.
    pub fn matches(&self, q: &BagQos) -> bool {
        (!self.reliable || q.reliability == "reliable")
            && (!self.transient_local || q.durability == "transient_local")
    }

    pub fn policies(&self) -> QosPolicies {
        let b = QosPolicyBuilder::new()
            .history(rustdds::policy::History::KeepLast { depth: self.depth })
            .durability(if self.transient_local {
                Durability::TransientLocal
            } else {
                Durability::Volatile
            });
        let b = if self.reliable {
            b.reliable(rustdds::Duration::from_millis(100))
        } else {
            b.best_effort()
        };
        b.build()
    }

    pub fn describe(&self) -> String {
        format!(
            "{}, {}, keep last {}",
            if self.reliable {
                "reliable"
            } else {
                "best effort"
            },
            if self.transient_local {
                "transient local"
            } else {
                "volatile"
            },
            self.depth
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(
            ros_topic_name("rt/arm1/wrench").as_deref(),
            Some("/arm1/wrench")
        );
        assert_eq!(ros_topic_name("rt/clock").as_deref(), Some("/clock"));
        assert_eq!(ros_topic_name("rq/arm1/arm/get_parametersRequest"), None);
        assert_eq!(ros_topic_name("ros_discovery_info"), None);
        assert_eq!(ros_topic_name("rt/"), None);
        assert_eq!(dds_topic_name("/team/status"), "rt/team/status");
        assert_eq!(
            ros_type_name("geometry_msgs::msg::dds_::WrenchStamped_").as_deref(),
            Some("geometry_msgs/msg/WrenchStamped")
        );
        assert_eq!(ros_type_name("geometry_msgs::srv::dds_::X_"), None);
        assert_eq!(ros_type_name("Foo"), None);
        assert_eq!(ros_type_name("a::msg::dds_::_"), None);
    }

    #[test]
    fn reader_qos_adapts_to_offers() {
        let rel = BagQos::reliable(10);
        let be = BagQos::best_effort(5);
        let latched = BagQos::reliable(1).transient_local();
        let q = ReaderQos::for_offers(std::slice::from_ref(&rel), 100, false);
        assert!(q.reliable && !q.transient_local);
        let q = ReaderQos::for_offers(&[rel.clone(), be.clone()], 100, false);
        assert!(!q.reliable && !q.transient_local);
        assert!(q.matches(&rel) && q.matches(&be));
        let q = ReaderQos::for_offers(std::slice::from_ref(&latched), 100, false);
        assert!(q.reliable && q.transient_local);
        assert!(
            !q.matches(&rel),
            "a transient-local reader does not match a volatile writer"
        );
        let q = ReaderQos::for_offers(&[latched, rel.clone()], 100, false);
        assert!(q.reliable && !q.transient_local && q.matches(&rel));
        assert!(q.policies().is_reliable());
        let q = ReaderQos::for_offers(std::slice::from_ref(&rel), 100, true);
        assert!(!q.reliable && q.matches(&rel) && !q.policies().is_reliable());
    }

    #[test]
    fn durations() {
        assert_eq!(
            duration_to_qos(rustdds::Duration::INFINITE),
            QosTime::INFINITE
        );
        assert_eq!(
            duration_to_qos(rustdds::Duration::from_millis(1500)),
            QosTime {
                sec: 1,
                nsec: 500_000_000
            }
        );
    }
}

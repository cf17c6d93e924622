//! Helpers of the tests that use rustdds directly, without the ROS layer: a loopback participant, a
//! reliable volatile QoS, a numbered sample and its topic, writer and reader.

#![allow(dead_code)]

use ros2_client::dds::rustdds::no_key::{DataReaderCdr, DataWriterCdr};
use ros2_client::dds::rustdds::{
    policy, DomainParticipant, DomainParticipantBuilder, QosPolicies, QosPolicyBuilder, Topic,
    TopicKind,
};
use serde::{Deserialize, Serialize};

/// A numbered sample.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Sample {
    pub n: i32,
}

/// A participant on `domain`, loopback only.
pub fn participant(domain: u16) -> DomainParticipant {
    DomainParticipantBuilder::new(domain)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()
        .expect("participant")
}

/// Reliable (100 ms blocking), volatile, keep last 100.
pub fn reliable() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(policy::Reliability::Reliable {
            max_blocking_time: ros2_client::dds::rustdds::Duration::from_millis(100),
        })
        .durability(policy::Durability::Volatile)
        .history(policy::History::KeepLast { depth: 100 })
        .build()
}

/// The topic `name` of [`Sample`]s.
pub fn topic(dp: &DomainParticipant, name: &str, qos: &QosPolicies) -> Topic {
    dp.create_topic(name.into(), "coop::Sample".into(), qos, TopicKind::NoKey)
        .unwrap()
}

/// A writer of `topic` in a publisher of its own.
pub fn writer(dp: &DomainParticipant, topic: &Topic, qos: &QosPolicies) -> DataWriterCdr<Sample> {
    dp.create_publisher(qos)
        .unwrap()
        .create_datawriter_no_key_cdr::<Sample>(topic, None)
        .unwrap()
}

/// A reader of `topic` in a subscriber of its own.
pub fn reader(dp: &DomainParticipant, topic: &Topic, qos: &QosPolicies) -> DataReaderCdr<Sample> {
    dp.create_subscriber(qos)
        .unwrap()
        .create_datareader_no_key_cdr::<Sample>(topic, None)
        .unwrap()
}

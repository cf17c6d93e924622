//! The recorder as a component of a container (coop_recorder::ContainerRecorder): every message
//! the container's publishers publish, in memory; lossless when a full queue makes the publisher
//! wait, exactly counted when it drops. Bags are read back by the Python `mcap` +
//! `mcap-ros2-support` and `rosbags` readers (tests/python/recorder_check.py). Domains 230-231.

use crate::common;

use std::path::Path;
use std::time::Duration;

use common::*;
use coop_msgs::bag::BagOptions;
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::{Vector3, Wrench, WrenchStamped};
use coop_msgs::std_msgs::{Header, String as RosString};
use coop_recorder::config::Selection;
use coop_recorder::{ContainerRecorder, RecordSummary, RecorderConfig};
use coop_runtime::qos;
use coop_runtime::record_tap::WhenFull;
use serde_json::{json, Value};

fn wrench(k: u32) -> WrenchStamped {
    WrenchStamped {
        header: Header {
            stamp: Time {
                sec: (k / 1000) as i32,
                nanosec: (k % 1000) * 1_000_000,
            },
            frame_id: "arm1_ft_sensor".into(),
        },
        wrench: Wrench {
            force: Vector3 {
                x: f64::from(k),
                y: -0.5,
                z: 9.81,
            },
            torque: Vector3::default(),
        },
    }
}

fn config(bag: &Path, depth: i32, queue_full: WhenFull) -> RecorderConfig {
    RecorderConfig {
        output: bag.to_path_buf(),
        selection: Selection {
            all: true,
            topics: vec![],
            regex: None,
            exclude: Some(regex::Regex::new("^(?:/not_recorded)$").unwrap()),
        },
        bag: BagOptions::default(),
        queue_depth: depth,
        discovery_period: Duration::from_millis(100),
        msg_paths: vec![],
        best_effort: false,
        summary_file: Some(bag.with_extension("summary.json")),
        queue_full,
        publisher_counts: None,
    }
}

fn quiet() -> coop_recorder::recorder::LogFn {
    std::sync::Arc::new(|_: &str, _: &str| {})
}

fn topic<'a>(s: &'a RecordSummary, name: &str) -> &'a coop_recorder::recorder::TopicSummary {
    s.topics
        .iter()
        .find(|t| t.topic == name)
        .unwrap_or_else(|| panic!("{name} not recorded: {:?}", s.topics))
}

/// A queue of 4 messages and 3000 publishes back to back: the publisher waits for the recorder,
/// so the bag holds every message, in order, and says so; a topic the selection excludes gets no
/// tap; a latched topic published before the others is there too.
#[test]
fn in_memory_recording_waits_and_loses_nothing() {
    let c = loopback_container(230);
    let bag = bag_path("component_wait");
    let rec = ContainerRecorder::start(&c, config(&bag, 4, WhenFull::Wait), quiet()).unwrap();
    // a second recorder in the same container is refused
    assert!(ContainerRecorder::start(
        &c,
        config(&bag_path("component_second"), 4, WhenFull::Wait),
        quiet()
    )
    .is_err());
    let node = c.node("pub").build().unwrap();
    let latched = node
        .publisher::<RosString>("/robot1/robot_description", qos::latched())
        .unwrap();
    let desc = RosString {
        data: "<robot name='r'/>".into(),
    };
    latched.publish(desc.clone()).unwrap();
    let w = node
        .publisher::<WrenchStamped>("/arm1/wrench", qos::sensor_data())
        .unwrap();
    let excluded = node
        .publisher::<RosString>("/not_recorded", qos::reliable_state())
        .unwrap();
    let n = 3000u32;
    let sent: Vec<WrenchStamped> = (0..n).map(wrench).collect();
    for m in &sent {
        w.publish(m.clone()).unwrap();
        excluded.publish(desc.clone()).unwrap();
    }
    let s = rec.finish().unwrap();
    let t = topic(&s, "/arm1/wrench");
    assert_eq!(
        (t.published, t.written, t.missing()),
        (u64::from(n), u64::from(n), 0)
    );
    assert!(
        t.reader_qos.contains("wait when full") && !t.reader_qos.contains("waited 0 times"),
        "a queue of 4 must have made the publisher wait: {}",
        t.reader_qos
    );
    assert_eq!(topic(&s, "/robot1/robot_description").written, 1);
    assert!(s.topics.iter().all(|t| t.topic != "/not_recorded"));
    assert_eq!(s.missing(), 0);
    // the summary file says the same
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(bag.with_extension("summary.json")).unwrap())
            .unwrap();
    assert_eq!(file["source"], "container");
    assert_eq!(file["missing"], 0);
    // and the independent readers find every message, equal to what was published
    let expected = json!({
        "topics": {
            "/arm1/wrench": topic_spec(&sent, "exact", "best_effort", "volatile"),
            "/robot1/robot_description": topic_spec(&[desc], "exact", "reliable", "transient_local"),
        },
        "absent": ["/not_recorded"],
    });
    let res = check_bag("full", &bag, &expected);
    assert_ok(&res, "(in-container recorder)");
    c.close(Duration::from_millis(0));
}

/// Drop mode (realtime): the publisher never waits; what a full queue dropped is counted, and
/// published = in the bag + dropped, exactly.
#[test]
fn in_memory_recording_drops_and_counts_exactly() {
    let c = loopback_container(231);
    let bag = bag_path("component_drop");
    let rec = ContainerRecorder::start(&c, config(&bag, 4, WhenFull::Drop), quiet()).unwrap();
    let node = c.node("pub").build().unwrap();
    let w = node
        .publisher::<WrenchStamped>("/arm1/wrench", qos::sensor_data())
        .unwrap();
    let n = 20_000u32;
    for k in 0..n {
        w.publish(wrench(k)).unwrap();
    }
    let s = rec.finish().unwrap();
    let t = topic(&s, "/arm1/wrench");
    assert_eq!(t.published, u64::from(n));
    assert!(t.missed > 0, "20000 publishes into a queue of 4 must drop");
    assert_eq!(t.written + t.missed, t.published, "{t:?}");
    assert_eq!(t.missing(), t.missed);
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(
        meta.contains(&format!("missing:/arm1/wrench: \"{}\"", t.missed))
            || meta.contains(&format!("missing:/arm1/wrench: {}", t.missed))
            || meta.contains(&format!("missing:/arm1/wrench\": \"{}\"", t.missed)),
        "metadata.yaml names the loss: {meta}"
    );
    let res = check_bag("full", &bag, &json!({"topics": {}, "absent": []}));
    assert_ok(&res, "(in-container recorder, drop mode)");
    c.close(Duration::from_millis(0));
}

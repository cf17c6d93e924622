//! Same-host discovery past twelve participants (third_party/rustdds/PATCHED.md, fourth change): the 13th and
//! 14th participant of a host (participant ids 12 and 13) find each other. Upstream rustdds announced SPDP only to
//! the well-known ports of ids 0..12 when loopback multicast is off, so two late participants never met: the
//! 8-arm team in one process per node (15 participants) never started.
//! Fourteen containers in one domain; a publisher in the last and a subscription in the one before it.
//! ROS_DOMAIN_ID 57 (fixed, this test only).

use std::time::{Duration, Instant};

use coop_msgs::std_msgs::String as Text;
use coop_runtime::qos;
use coop_runtime::Container;

const DOMAIN: u16 = 57;
const PARTICIPANTS: usize = 14;

fn container() -> Container {
    coop_test_support::runtime::loopback_container(DOMAIN)
}

#[test]
fn the_thirteenth_and_fourteenth_participant_discover_each_other() {
    // Created one after another, so they take participant ids 0..14 in order.
    let containers: Vec<Container> = (0..PARTICIPANTS).map(|_| container()).collect();
    let (late_a, late_b) = (&containers[PARTICIPANTS - 2], &containers[PARTICIPANTS - 1]);
    let sub_node = late_a.node("late_listener").build().unwrap();
    let pub_node = late_b.node("late_talker").build().unwrap();
    let sub = sub_node
        .subscription::<Text>("/dds_test/late", qos::reliable_state())
        .unwrap();
    let publ = pub_node
        .publisher::<Text>("/dds_test/late", qos::reliable_state())
        .unwrap();

    // A loaded machine: SPDP repeats every few seconds; allow 90 s.
    let t0 = Instant::now();
    let mut got = None;
    while t0.elapsed() < Duration::from_secs(90) && got.is_none() {
        publ.publish(Text {
            data: "hello".into(),
        })
        .unwrap();
        got = sub.recv_timeout(Duration::from_millis(200));
    }
    let got = got.unwrap_or_else(|| {
        panic!(
            "participants {} and {} of domain {DOMAIN} did not discover each other within 90 s",
            PARTICIPANTS - 2,
            PARTICIPANTS - 1
        )
    });
    assert_eq!(got.data, "hello");
    eprintln!("discovered after {:.1} s", t0.elapsed().as_secs_f64());
    for c in &containers {
        c.close(Duration::from_millis(10));
    }
}

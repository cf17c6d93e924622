//! On the wall clock (no `use_sim_time`: realtime) the markers node paces itself: news that comes
//! before `period` has passed since the last publication makes it idle until then (not until the next
//! message), and it publishes once the period is up; without news it publishes nothing. A container
//! with in-memory delivery, ROS domain 38 (loopback, no peer). No timing assert: the node's own
//! deadline is checked against the period, and the wait for the second array is bounded only to turn
//! a hang into a failure.

use std::time::{Duration, Instant};

use coop_msgs::msg::TeamStatus;
use coop_runtime::Turn;

use crate::common::{markers_node, Team};

const DOMAIN: u16 = 38;

#[test]
fn on_the_wall_clock_news_waits_for_the_period_then_is_published() {
    let c = coop_test_support::runtime::loopback_container(DOMAIN);
    let mut node = markers_node(&c, &["-p", "period:=0.2"]);
    let team = Team::new(&c);

    team.status
        .publish(Team::status_of(TeamStatus::WAITING, "waiting for the arms"))
        .unwrap();
    assert_eq!(node.spin_once(Instant::now()).unwrap(), Turn::Busy);
    let first = team.markers.try_recv().expect("the first news at once");
    assert_eq!(first.markers.len(), 2, "the outline and the status");
    assert_eq!(first.markers[1].text, "WAITING: waiting for the arms");

    team.status
        .publish(Team::status_of(TeamStatus::RUNNING, ""))
        .unwrap();
    let now = Instant::now();
    let until = match node.spin_once(now).unwrap() {
        Turn::Busy => match node.spin_once(now).unwrap() {
            Turn::Idle { until } => until,
            t => panic!("{t:?}"),
        },
        Turn::Idle { until } => until,
        t => panic!("{t:?}"),
    };
    let until = until.expect("news waiting: idle until the period is up, not until a message");
    assert!(
        until > now && until <= now + Duration::from_millis(200),
        "{:?}",
        until - now
    );
    assert!(team.markers.try_recv().is_none(), "not before the period");

    let deadline = Instant::now() + Duration::from_secs(10);
    let second = loop {
        if let Some(m) = team.markers.try_recv() {
            break m;
        }
        assert!(Instant::now() < deadline, "no second marker array");
        if let Turn::Idle { until: Some(t) } = node.spin_once(Instant::now()).unwrap() {
            std::thread::sleep(t.saturating_duration_since(Instant::now()));
        }
    };
    assert_eq!(second.markers[1].text, "RUNNING");
    // nothing new: nothing published, idle until a message
    std::thread::sleep(Duration::from_millis(250));
    assert_eq!(
        node.spin_once(Instant::now()).unwrap(),
        Turn::Idle { until: None }
    );
    assert!(team.markers.try_recv().is_none());
    assert_eq!(node.published(), 2);
}

//! The markers node in a container on sim time (in-memory delivery; ROS domain 35, loopback, no peer),
//! turned by the test after each scripted step of a team (`common::Team`: /clock, the internal wrench,
//! the desired and actual poses, the team status), so what it publishes is exact. Checked: nothing
//! before the first /clock; one MarkerArray per 50 ms of simulated time while news comes (steps 0, 50,
//! ..., 250), each stamped with its step's time; the markers of each (outline at +-size/2, one arrow
//! per arm from rho_i to rho_i + 0.01 m/N f_int,i coloured green / yellow / red, the two paths with a
//! point every 6 mm of motion and at most `path.max_points`, the status text and colour); a NaN wrench
//! and a NaN pose are counted and never drawn; nothing while only the clock and the same status come;
//! a changed status is news again.

use std::time::Instant;

use coop_markers_node::color;
use coop_markers_node::scene::Counts;
use coop_markers_node::MarkersNode;
use coop_msgs::msg::TeamStatus;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::visualization_msgs::{Marker, MarkerArray};
use coop_runtime::Turn;

use crate::common::{desired_x, force, markers_node, stamp, Team, RHO};

const DOMAIN: u16 = 35;
const MAX_POINTS: usize = 20;

/// Turns the node until it is idle (a bounded number of turns).
fn turn(node: &mut MarkersNode) -> Turn {
    for _ in 0..10 {
        match node.spin_once(Instant::now()).unwrap() {
            Turn::Busy => continue,
            t => return t,
        }
    }
    panic!("the markers node is still busy after 10 turns");
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn check_path(m: &Marker, ns: &str, k: i64, y: f64) {
    assert_eq!((m.ns.as_str(), m.r#type), (ns, Marker::LINE_STRIP));
    assert_eq!(m.header.frame_id, "world", "the poses' frame");
    // a point every third step (6 mm of motion; 4 mm is below the 5 mm spacing), the newest MAX_POINTS
    let kept: Vec<i64> = (0..=k).filter(|j| j % 3 == 0).collect();
    let kept = &kept[kept.len().saturating_sub(MAX_POINTS)..];
    assert_eq!(m.points.len(), kept.len(), "{ns} at step {k}");
    for (p, j) in m.points.iter().zip(kept) {
        assert!(
            close(p.x, desired_x(*j)) && close(p.y, y) && close(p.z, 1.0),
            "{ns} at step {k}: point of step {j} is {p:?}"
        );
    }
}

fn check_arrows(a: &MarkerArray, k: i64) {
    let arrows: Vec<&Marker> = a
        .markers
        .iter()
        .filter(|m| m.ns == "internal_force")
        .collect();
    assert_eq!(arrows.len(), 4, "one arrow per arm");
    for (i, m) in arrows.iter().enumerate() {
        assert_eq!((m.id, m.r#type), (i as i32 + 1, Marker::ARROW));
        assert_eq!(m.header.frame_id, "object");
        assert!(m.frame_locked);
        let (from, to) = (&m.points[0], &m.points[1]);
        assert_eq!(
            [from.x, from.y, from.z],
            RHO[i],
            "arm {}: from rho_i",
            i + 1
        );
        let f = force(i, k);
        for (got, (r, f)) in [to.x, to.y, to.z].iter().zip(RHO[i].iter().zip(f)) {
            assert!(
                close(*got, r + 0.01 * f),
                "arm {}: tip {to:?} at step {k}",
                i + 1
            );
        }
        let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert_eq!(m.color, color::force_color(norm, 40.0), "arm {}", i + 1);
    }
    // 0 N green, 20 N yellow, 50 N red
    let rgb = |m: &Marker| (m.color.r, m.color.g, m.color.b);
    assert_eq!(rgb(arrows[0]), (0.0, 1.0, 0.0));
    assert_eq!(rgb(arrows[1]), (1.0, 1.0, 0.0));
    assert_eq!(rgb(arrows[2]), (1.0, 0.0, 0.0));
}

#[test]
fn on_sim_time_one_marker_array_per_period_while_news_comes_with_exact_markers() {
    let c = coop_test_support::runtime::loopback_container(DOMAIN);
    let max = format!("path.max_points:={MAX_POINTS}");
    let mut node = markers_node(&c, &["-p", "use_sim_time:=true", "-p", &max]);
    let team = Team::new(&c);
    team.status
        .publish(Team::status_of(TeamStatus::RUNNING, ""))
        .unwrap();
    turn(&mut node);
    assert!(
        team.markers.try_recv().is_none(),
        "nothing before the first /clock (no simulated time yet)"
    );

    let mut published: Vec<(i64, MarkerArray)> = vec![];
    let collect = |k: i64, published: &mut Vec<(i64, MarkerArray)>| {
        while let Some(m) = team.markers.try_recv() {
            published.push((k, m));
        }
    };
    for k in 0..=250 {
        team.step(k);
        if k == 60 {
            let mut bad = Team::wrench_of(k);
            bad.arms[1].internal.force.x = f64::NAN;
            team.wrench.publish(bad).unwrap();
        }
        if k == 70 {
            let mut bad = Team::pose_of(k, 0.01);
            bad.pose.position.y = f64::NAN;
            team.pose.publish(bad).unwrap();
        }
        if k == 120 {
            team.status
                .publish(Team::status_of(TeamStatus::STOPPED, "duration reached"))
                .unwrap();
        }
        let t = turn(&mut node);
        if k % 50 != 0 {
            assert_eq!(
                t,
                Turn::Idle { until: None },
                "sim time: the next /clock wakes it"
            );
        }
        collect(k, &mut published);
    }
    // only the clock and the status heartbeat (unchanged): no news
    for k in 251..=400 {
        team.clock.publish(Clock { clock: stamp(k) }).unwrap();
        if k % 50 == 0 {
            team.status
                .publish(Team::status_of(TeamStatus::STOPPED, "duration reached"))
                .unwrap();
        }
        turn(&mut node);
        collect(k, &mut published);
    }
    // a changed status is news
    team.clock.publish(Clock { clock: stamp(401) }).unwrap();
    team.status
        .publish(Team::status_of(TeamStatus::RUNNING, "operator: resumed"))
        .unwrap();
    turn(&mut node);
    collect(401, &mut published);

    let steps: Vec<i64> = published.iter().map(|(k, _)| *k).collect();
    assert_eq!(steps, [0, 50, 100, 150, 200, 250, 401]);
    assert_eq!(node.published(), 7);
    assert_eq!(
        node.counts(),
        Counts {
            bad_wrenches: 1,
            bad_poses: 1
        }
    );
    for (k, a) in &published {
        for m in &a.markers {
            assert_eq!(m.header.stamp, stamp(*k), "{} stamped with its step", m.ns);
            assert_eq!(m.action, Marker::ADD);
            assert!(
                m.points
                    .iter()
                    .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite()),
                "step {k}: {} {} has a non-finite point",
                m.ns,
                m.id
            );
        }
        let outline = &a.markers[0];
        assert_eq!(
            (outline.ns.as_str(), outline.r#type),
            ("object", Marker::LINE_LIST)
        );
        assert_eq!(outline.header.frame_id, "object");
        let (xs, ys): (Vec<f64>, Vec<f64>) = outline
            .points
            .iter()
            .map(|p| (p.x.abs(), p.y.abs()))
            .unzip();
        assert!(
            xs.iter().all(|x| *x == 0.6) && ys.iter().all(|y| *y == 0.4),
            "+-size/2"
        );
        check_arrows(a, (*k).min(250));
    }
    // step 0: the outline, 4 arrows, the status; each path has one point (no strip yet)
    let first = &published[0].1;
    let ns: Vec<&str> = first.markers.iter().map(|m| m.ns.as_str()).collect();
    assert_eq!(
        ns,
        [
            "object",
            "internal_force",
            "internal_force",
            "internal_force",
            "internal_force",
            "status"
        ]
    );
    assert_eq!(first.markers[5].text, "RUNNING");
    assert_eq!(first.markers[5].color, color::RUNNING);
    // from step 50: both paths
    for (k, a) in &published[1..6] {
        assert_eq!(a.markers.len(), 8, "step {k}");
        check_path(&a.markers[5], "desired_path", *k, 0.0);
        check_path(&a.markers[6], "actual_path", *k, 0.01);
        let status = &a.markers[7];
        assert_eq!(status.r#type, Marker::TEXT_VIEW_FACING);
        if *k < 150 {
            assert_eq!(status.text, "RUNNING");
        } else {
            assert_eq!(status.text, "STOPPED: duration reached");
            assert_eq!(status.color, color::STOPPED);
        }
    }
    assert_eq!(
        published[5].1.markers[5].points.len(),
        MAX_POINTS,
        "the window"
    );
    let last = &published[6].1;
    assert_eq!(last.markers[7].text, "RUNNING: operator: resumed");
    node.finish().unwrap();
}

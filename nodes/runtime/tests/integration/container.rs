//! In-process behaviour of the container: in-memory delivery between nodes of one
//! participant, keep-last queues, latched topics, select over several inputs, parameters
//! on the read path, sim time from an in-process /clock, DDS between two containers.

use crate::common;

use std::time::Duration;

use coop_msgs::geometry_msgs::WrenchStamped;
use coop_msgs::rosgraph_msgs::Clock as ClockMsg;
use coop_msgs::std_msgs::String as StringMsg;
use coop_runtime::params::{Param, ParamValue};
use coop_runtime::qos::{self, History};
use coop_runtime::{select, Container, ContainerOptions, RosArgs, RuntimeError};
use coop_test_support::runtime::loopback;

fn container(index: u16, args: &[&str]) -> Container {
    loopback(common::domain(20 + index)).args(args).build()
}

fn s(t: &str) -> StringMsg {
    StringMsg { data: t.into() }
}

#[test]
fn nodes_of_one_container_talk_in_memory_synchronously() {
    let c = container(0, &[]);
    let a = c.node("a").build().unwrap();
    let b = c.node("b").build().unwrap();
    let sub = b
        .subscription::<StringMsg>("/x", qos::reliable_state())
        .unwrap();
    let publ = a
        .publisher::<StringMsg>("/x", qos::reliable_state())
        .unwrap();
    assert_eq!(publ.local_subscription_count(), 1);
    assert!(
        !publ.has_remote_subscribers(),
        "no one outside: DDS write skipped"
    );
    for i in 0..5 {
        publ.publish(s(&format!("m{i}"))).unwrap();
        // Delivered inside publish(): no DDS round trip could be this immediate.
        assert_eq!(sub.try_recv().unwrap().data, format!("m{i}"));
    }
    assert!(sub.try_recv().is_none());
    // The DDS copy of our own participant's samples is never delivered a second time.
    std::thread::sleep(Duration::from_millis(300));
    assert!(sub.try_recv().is_none());
    drop(sub);
    publ.publish(s("after")).unwrap();
    assert_eq!(publ.local_subscription_count(), 0);
}

#[test]
fn select_wakes_once_per_message_then_times_out() {
    let c = container(1, &[]);
    let n = c.node("n").build().unwrap();
    let sa = n
        .subscription::<StringMsg>("a", qos::reliable_state())
        .unwrap();
    let sb = n
        .subscription::<WrenchStamped>("b", qos::sensor_data())
        .unwrap();
    let pa = n
        .publisher::<StringMsg>("a", qos::reliable_state())
        .unwrap();
    let pb = n
        .publisher::<WrenchStamped>("b", qos::sensor_data())
        .unwrap();
    let stop = c.shutdown().clone();
    let t = std::thread::spawn(move || {
        for i in 0..3 {
            pa.publish(s(&i.to_string())).unwrap();
        }
        for i in 0..2 {
            let mut w = WrenchStamped::default();
            w.wrench.force.x = i as f64;
            pb.publish(w).unwrap();
        }
    });
    t.join().unwrap();
    let (mut na, mut nb, mut timeouts) = (0, 0, 0);
    loop {
        select! {
            recv(stop.receiver()) -> _ => unreachable!("no shutdown requested"),
            recv(sa.receiver()) -> m => { assert_eq!(m.unwrap().data, na.to_string()); na += 1; }
            recv(sb.receiver()) -> m => { assert_eq!(m.unwrap().wrench.force.x, nb as f64); nb += 1; }
            default(Duration::from_millis(100)) => { timeouts += 1; break; }
        }
    }
    assert_eq!((na, nb, timeouts), (3, 2, 1));
    // Shutdown wakes the same loop at once.
    c.shutdown().trigger();
    let mut woke = false;
    select! {
        recv(stop.receiver()) -> _ => woke = true,
        default(Duration::from_secs(5)) => {}
    }
    assert!(woke && c.shutdown().is_triggered());
}

#[test]
fn keep_last_queue_drops_the_oldest() {
    let c = container(2, &[]);
    let n = c.node("n").build().unwrap();
    let q = qos::sensor_data().history(History::KeepLast { depth: 2 });
    let sub = n.subscription::<StringMsg>("k", q.clone()).unwrap();
    let publ = n.publisher::<StringMsg>("k", q).unwrap();
    for i in 0..5 {
        publ.publish(s(&i.to_string())).unwrap();
    }
    assert_eq!(sub.dropped(), 3);
    assert_eq!(sub.try_recv().unwrap().data, "3");
    assert_eq!(sub.latest().unwrap().data, "4");
    assert!(sub.try_recv().is_none());
}

#[test]
fn latched_topic_reaches_a_late_local_subscriber() {
    let c = container(3, &[]);
    let a = c.node("a").build().unwrap();
    let publ = a
        .publisher::<StringMsg>("/robot_description", qos::latched())
        .unwrap();
    publ.publish(s("<robot/>")).unwrap();
    let b = c.node("b").build().unwrap();
    let sub = b
        .subscription::<StringMsg>("/robot_description", qos::latched())
        .unwrap();
    assert_eq!(sub.try_recv().unwrap().data, "<robot/>");
}

#[test]
fn names_remaps_and_conflicts() {
    let c = container(
        4,
        &[
            "--ros-args",
            "-r",
            "__ns:=/arm1",
            "-r",
            "b:__node:=bee",
            "-r",
            "in:=/global_in",
        ],
    );
    let a = c.node("a").build().unwrap();
    let b = c.node("b").build().unwrap();
    assert_eq!(a.fully_qualified_name(), "/arm1/a");
    assert_eq!(b.fully_qualified_name(), "/arm1/bee");
    assert_eq!(b.logger().name(), "arm1.bee");
    assert_eq!(a.resolve_topic("in").unwrap(), "/global_in");
    assert_eq!(a.resolve_topic("~/state").unwrap(), "/arm1/a/state");
    assert_eq!(a.resolve_topic("/abs").unwrap(), "/abs");
    assert!(matches!(
        a.resolve_topic("bad//name"),
        Err(RuntimeError::Name(_))
    ));
    // Same name twice in one container.
    assert!(matches!(c.node("a").build(), Err(RuntimeError::Name(_))));
    // A node that failed to build does not keep its name.
    let bad = c
        .node("c")
        .declare(Param::f64("x", 5.0).range(0.0, 1.0, 0.0))
        .build();
    assert!(matches!(bad, Err(RuntimeError::Param(_))));
    assert!(c.node("c").build().is_ok());
    // One topic, two Rust types: refused with the topic named.
    a.publisher::<StringMsg>("/t", qos::reliable_state())
        .unwrap();
    match b.subscription::<WrenchStamped>("/t", qos::reliable_state()) {
        Err(RuntimeError::Topic { topic, .. }) => assert_eq!(topic, "/t"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("type conflict accepted"),
    }
}

#[test]
fn parameters_reach_the_loop_without_locks() {
    let c = container(
        5,
        &["--ros-args", "-p", "gain:=2.5", "-p", "other:count:=7"],
    );
    let n = c
        .node("ctl")
        .declare(Param::f64("gain", 1.0).range(0.0, 10.0, 0.0))
        .declare(Param::i64("count", 3))
        .validator(|v| match (v.f64("gain"), v.i64("count")) {
            (Some(g), Some(k)) if g * k as f64 > 50.0 => {
                Err(format!("gain*count = {} > 50", g * k as f64))
            }
            _ => Ok(()),
        })
        .build()
        .unwrap();
    let gain = n.param::<f64>("gain").unwrap();
    let count = n.param::<i64>("count").unwrap();
    assert!(n.param::<bool>("gain").is_err());
    let mut watch = n.param_watcher();
    assert_eq!(
        (gain.get(), count.get()),
        (2.5, 3),
        "-p for another node ignored"
    );
    assert!(!watch.changed());
    n.params()
        .set("count", ParamValue::Integer(21))
        .unwrap_err();
    assert_eq!(count.get(), 3);
    n.params().set("count", ParamValue::Integer(10)).unwrap();
    assert_eq!(count.get(), 10);
    assert!(watch.changed() && !watch.changed());
}

#[test]
fn bad_params_file_is_an_error_naming_it() {
    let dir = std::env::temp_dir().join(format!("coop_rt_c_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("p.yaml");
    std::fs::write(&f, "n:\n  ros__parameters:\n    gain: [1.0, true]\n").unwrap();
    let args = RosArgs::parse(&["--ros-args", "--params-file", f.to_str().unwrap()]).unwrap();
    let e = Container::new(args, ContainerOptions::default())
        .err()
        .expect("must fail");
    let t = e.to_string();
    assert!(
        t.contains(f.to_str().unwrap()) && t.contains("'gain'"),
        "{t}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sim_time_from_an_in_process_clock_publisher() {
    let c = container(6, &["--ros-args", "-p", "ctl:use_sim_time:=true"]);
    let sim = c.node("sim").build().unwrap();
    let ctl = c.node("ctl").build().unwrap();
    assert!(!sim.clock().is_sim());
    assert!(ctl.clock().is_sim());
    assert_eq!(ctl.clock().now_nanos(), 0, "no /clock yet");
    let wall = sim.clock().now_nanos();
    assert!(wall > 1_600_000_000_000_000_000);
    let clk = sim.publisher::<ClockMsg>("/clock", qos::clock()).unwrap();
    let mut m = ClockMsg::default();
    m.clock.sec = 12;
    m.clock.nanosec = 500;
    clk.publish(m).unwrap();
    assert_eq!(ctl.clock().now_nanos(), 12_000_000_500);
    assert!(ctl.clock().sim_started());
    // Switching a wall-clock node to sim time at run time.
    sim.params()
        .set("use_sim_time", ParamValue::Boolean(true))
        .unwrap();
    assert_eq!(sim.clock().now_nanos(), 12_000_000_500);
}

#[test]
fn two_containers_talk_over_dds() {
    let d = 30;
    let a = container(d, &[]);
    let b = container(d, &[]);
    assert_eq!(a.domain_id(), b.domain_id());
    let na = a.node("talker").build().unwrap();
    let nb = b.node("listener").build().unwrap();
    let sub = nb
        .subscription::<WrenchStamped>("/dds_w", qos::reliable_state())
        .unwrap();
    let publ = na
        .publisher::<WrenchStamped>("/dds_w", qos::reliable_state())
        .unwrap();
    assert_eq!(
        publ.local_subscription_count(),
        0,
        "other participant: not in memory"
    );
    let mut got = None;
    for i in 0..200 {
        let mut w = WrenchStamped::default();
        w.header.frame_id = "f".into();
        w.wrench.torque.z = i as f64;
        publ.publish(w).unwrap();
        if let Some(m) = sub.recv_timeout(Duration::from_millis(100)) {
            got = Some(m);
            break;
        }
    }
    let m = got.expect("DDS delivery between two participants within 20 s");
    assert_eq!(m.header.frame_id, "f");
    assert!(publ.has_remote_subscribers());
    // The remote reader goes away: the gate closes again (bounded wait).
    drop(sub);
    drop(nb);
    drop(b);
    let t0 = std::time::Instant::now();
    while publ.has_remote_subscribers() && t0.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        !publ.has_remote_subscribers(),
        "reader loss not seen in 20 s"
    );
}

//! Composition: each node of one container with its own ROS arguments (namespace, name,
//! remaps, parameter files, `-p`), on top of the container's global ones.

use crate::common;

use std::io::Write;

use coop_msgs::std_msgs::String as StringMsg;
use coop_runtime::params::{Param, ParamValue};
use coop_runtime::{qos, Container, RosArgs, RuntimeError};
use coop_test_support::runtime::loopback;

fn container(index: u16, args: &[&str]) -> Container {
    loopback(common::domain(60 + index)).args(args).build()
}

fn args(a: &[&str]) -> RosArgs {
    let mut v = vec!["--ros-args"];
    v.extend_from_slice(a);
    RosArgs::parse(&v).unwrap()
}

fn file(name: &str, text: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("coop_rt_{}_{name}.yaml", std::process::id()));
    std::fs::File::create(&p)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    p
}

fn declare(c: &Container, a: RosArgs) -> coop_runtime::NodeBuilder {
    c.node("arm")
        .with_args(a)
        .declare(Param::i64("arm_id", 0))
        .declare(Param::f64("stiffness", 100.0))
}

#[test]
fn two_nodes_of_one_kind_get_their_own_namespace_file_and_params() {
    let shared = file(
        "shared",
        "/**:\n  ros__parameters:\n    stiffness: 150.0\n/arm1/arm:\n  ros__parameters:\n    arm_id: 1\n/arm2/arm:\n  ros__parameters:\n    arm_id: 2\n",
    );
    let f = shared.to_str().unwrap();
    // Global -p applies to both; each node's own -p and file come after it.
    let c = container(0, &["--ros-args", "-p", "arm:stiffness:=120.0"]);
    let a1 = declare(&c, args(&["-r", "__ns:=/arm1", "--params-file", f]))
        .build()
        .unwrap();
    let a2 = declare(
        &c,
        args(&[
            "-r",
            "__ns:=/arm2",
            "--params-file",
            f,
            "-p",
            "stiffness:=300.0",
        ]),
    )
    .build()
    .unwrap();
    assert_eq!(a1.fully_qualified_name(), "/arm1/arm");
    assert_eq!(a2.fully_qualified_name(), "/arm2/arm");
    assert_eq!(a1.params().get("arm_id"), Some(ParamValue::Integer(1)));
    assert_eq!(a2.params().get("arm_id"), Some(ParamValue::Integer(2)));
    // defaults < files (global none, node's) < -p (global, then node's)
    assert_eq!(
        a1.params().get("stiffness"),
        Some(ParamValue::Double(120.0))
    );
    assert_eq!(
        a2.params().get("stiffness"),
        Some(ParamValue::Double(300.0))
    );
    assert_eq!(c.node_names(), vec!["/arm1/arm", "/arm2/arm"]);
    // Relative topics resolve in each node's namespace; in memory between them.
    let sub = a2
        .subscription::<StringMsg>("/arm1/ee_pose_text", qos::reliable_state())
        .unwrap();
    let publ = a1
        .publisher::<StringMsg>("ee_pose_text", qos::reliable_state())
        .unwrap();
    assert_eq!(publ.topic(), "/arm1/ee_pose_text");
    publ.publish(StringMsg { data: "x".into() }).unwrap();
    assert_eq!(sub.try_recv().unwrap().data, "x");
    let _ = std::fs::remove_file(shared);
}

#[test]
fn node_remaps_win_over_global_ones_and_stay_local() {
    let c = container(1, &["--ros-args", "-r", "chatter:=/global_chatter"]);
    let a = c
        .node("talker")
        .with_args(args(&["-r", "chatter:=/own_chatter", "-r", "__node:=left"]))
        .build()
        .unwrap();
    let b = c.node("talker").namespace("/other").build().unwrap();
    assert_eq!(a.fully_qualified_name(), "/left");
    assert_eq!(a.resolve_topic("chatter").unwrap(), "/own_chatter");
    assert_eq!(b.resolve_topic("chatter").unwrap(), "/global_chatter");
    // Without the global arguments only the node's own apply.
    let d = c
        .node("talker")
        .namespace("/third")
        .use_global_arguments(false)
        .build()
        .unwrap();
    assert_eq!(d.resolve_topic("chatter").unwrap(), "/third/chatter");
}

#[test]
fn names_are_unique_per_container_and_errors_name_the_node_file() {
    let c = container(2, &[]);
    let _a = declare(&c, args(&["-r", "__ns:=/arm1"])).build().unwrap();
    match declare(&c, args(&["-r", "__ns:=/arm1"])).build() {
        Err(RuntimeError::Name(e)) => {
            assert_eq!(e.name, "/arm1/arm");
            assert!(e.reason.contains("already exists"), "{}", e.reason);
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("a second /arm1/arm was accepted"),
    }
    let bad = file("bad", "/arm2/arm:\n  ros__parameters:\n    arm_id: [oops\n");
    let e = declare(
        &c,
        args(&["-r", "__ns:=/arm2", "--params-file", bad.to_str().unwrap()]),
    )
    .build()
    .err()
    .expect("malformed file refused");
    assert!(e.to_string().contains(bad.to_str().unwrap()), "{e}");
    // The failed build did not keep its name.
    let ok = declare(&c, args(&["-r", "__ns:=/arm2"])).build().unwrap();
    assert_eq!(ok.fully_qualified_name(), "/arm2/arm");
    let _ = std::fs::remove_file(bad);
}

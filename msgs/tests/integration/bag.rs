//! The bag writer against two independent readers (Python `mcap` + `mcap-ros2-support`, and
//! `rosbags`), plus crash behaviour: copies taken mid-write, a SIGKILLed writer, a full disk.

use crate::common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use coop_msgs::bag::{qos_profiles_to_yaml, BagError, BagOptions, BagWriter, QosProfile, TopicId};
use coop_msgs::builtin_interfaces::Time;
use coop_msgs::geometry_msgs::WrenchStamped;
use coop_msgs::msg::{InternalWrenchArray, TeamStatus};
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::rcl_interfaces::Log;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::sensor_msgs::JointState;
use coop_msgs::tf2_msgs::TFMessage;
use coop_msgs::{to_cdr, RosMessage};
use serde_json::Value;

const T0: u64 = 1_700_000_000_000_000_000;

struct TopicDef {
    name: &'static str,
    type_name: &'static str,
    definition: String,
    hash: String,
    qos: Vec<QosProfile>,
}

fn topic<T: RosMessage>(name: &'static str, qos: Vec<QosProfile>) -> TopicDef {
    TopicDef {
        name,
        type_name: T::TYPE_NAME,
        definition: T::definition(),
        hash: T::type_hash(),
        qos,
    }
}

fn topics() -> Vec<TopicDef> {
    vec![
        topic::<Clock>("/clock", vec![QosProfile::best_effort(1)]),
        topic::<JointState>("/arm1/joint_states", vec![QosProfile::reliable(10)]),
        topic::<WrenchStamped>(
            "/arm1/wrench",
            vec![QosProfile::best_effort(5), QosProfile::reliable(10)],
        ),
        topic::<TFMessage>("/tf", vec![QosProfile::reliable(100)]),
        topic::<InternalWrenchArray>("/object/internal_wrench", vec![QosProfile::reliable(10)]),
        topic::<Odometry>("/platform1/odom", vec![]),
        topic::<TeamStatus>(
            "/team/status",
            vec![QosProfile::reliable(1).transient_local()],
        ),
        topic::<Log>("/rosout", vec![QosProfile::reliable(1000)]),
    ]
}

/// Message `k` on topic `t`: (cdr, json); values depend on both so mix-ups show.
fn message(t: usize, k: u64) -> (Vec<u8>, Value) {
    fn enc<T: RosMessage>(m: T) -> (Vec<u8>, Value) {
        (to_cdr(&m).unwrap(), serde_json::to_value(&m).unwrap())
    }
    let kf = k as f64;
    let stamp = Time::from_nanos((k * 1_000_000) as i64);
    match t {
        0 => enc(Clock { clock: stamp }),
        1 => {
            let mut m = JointState::default();
            m.header.stamp = stamp;
            m.name = (1..=7).map(|j| format!("arm1_joint{j}")).collect();
            m.position = (0..7).map(|j| 0.001 * kf + j as f64).collect();
            m.velocity = (0..7).map(|j| -0.5 * j as f64 + kf).collect();
            enc(m)
        }
        2 => {
            let mut m = WrenchStamped::default();
            m.header.stamp = stamp;
            m.header.frame_id = "arm1_ft_sensor".into();
            m.wrench = common::wrench(kf + 0.5);
            enc(m)
        }
        3 => enc(TFMessage {
            transforms: (0..(k % 4) as usize)
                .map(|i| common::tfs(&format!("f{i}"), kf))
                .collect(),
        }),
        4 => {
            let mut m = InternalWrenchArray::default();
            m.header.stamp = stamp;
            m.arms = (1..=4).map(common::iw).collect();
            m.arms[(k % 4) as usize].internal.force.x = kf;
            enc(m)
        }
        5 => {
            let mut m = Odometry::default();
            m.header.stamp = stamp;
            m.child_frame_id = "platform1".into();
            m.pose.pose = common::pose(kf);
            m.twist.covariance = common::cov(kf);
            enc(m)
        }
        6 => enc(TeamStatus {
            state: (k % 4) as u8,
            reason: format!("step {k}"),
            arm_names: vec!["arm1".into(), "arm2".into()],
            arm_ready: vec![k.is_multiple_of(2), true],
            arm_fault: vec![false, k.is_multiple_of(3)],
            ..Default::default()
        }),
        _ => enc(Log {
            stamp,
            level: Log::INFO,
            name: "recorder".into(),
            msg: format!("message {k} \"quoted\" ünïcode"),
            file: "bag.rs".into(),
            function: "message".into(),
            line: k as u32,
        }),
    }
}

fn log_time(t: usize, k: u64) -> u64 {
    T0 + k * 1_000_000 + t as u64 * 10
}

fn add_all(w: &mut BagWriter, defs: &[TopicDef]) -> Vec<TopicId> {
    defs.iter()
        .map(|d| {
            w.add_topic_with_hash(
                d.name,
                d.type_name,
                &d.definition,
                &qos_profiles_to_yaml(&d.qos),
                &d.hash,
            )
            .unwrap()
        })
        .collect()
}

/// Writes steps `range` of every topic, returns the expected (topic, log, publish, json).
fn write_steps(
    w: &mut BagWriter,
    ids: &[TopicId],
    range: std::ops::Range<u64>,
) -> Vec<(usize, u64, u64, Value)> {
    let mut exp = Vec::new();
    for k in range {
        for (t, id) in ids.iter().enumerate() {
            let (cdr, json) = message(t, k);
            let lt = log_time(t, k);
            w.write_id(*id, lt, lt - 500, &cdr).unwrap();
            exp.push((t, lt, lt - 500, json));
        }
    }
    exp
}

fn run_py(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Value {
    let mut c = Command::new(common::python());
    c.arg(common::script("bag_read_check.py"));
    for a in args {
        c.arg(a);
    }
    let out = c.output().expect("run python");
    assert!(
        out.status.success(),
        "bag_read_check.py failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn small_chunks() -> BagOptions {
    BagOptions {
        chunk_size: 16 * 1024,
        ..Default::default()
    }
}

#[test]
fn a_bag_is_read_back_by_mcap_and_rosbags() {
    let root = common::scratch("bag_full");
    let dir = root.join("run1");
    let defs = topics();
    let mut w = BagWriter::create_with(&dir, small_chunks()).unwrap();
    let ids = add_all(&mut w, &defs);
    w.set_custom_data("experiment", "figure eight, unbiased");
    let exp = write_steps(&mut w, &ids, 0..150);
    let meta = w.finish().unwrap();
    let n = exp.len() as u64;
    assert_eq!(meta.message_count, n);
    assert_eq!(meta.starting_time_ns, log_time(0, 0));
    assert_eq!(meta.duration_ns, log_time(7, 149) - log_time(0, 0));
    assert!(dir.join("run1_0.mcap").exists());
    assert!(!dir.join("metadata.yaml.tmp").exists());

    // metadata.yaml as Jazzy writes it
    let y: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(dir.join("metadata.yaml")).unwrap()).unwrap();
    let b = &y["rosbag2_bagfile_information"];
    assert_eq!(b["version"], 9);
    assert_eq!(b["storage_identifier"], "mcap");
    assert_eq!(b["ros_distro"], "jazzy");
    assert_eq!(b["message_count"], n);
    assert_eq!(b["relative_file_paths"][0], "run1_0.mcap");
    assert_eq!(b["files"][0]["path"], "run1_0.mcap");
    assert_eq!(b["files"][0]["message_count"], n);
    assert_eq!(b["custom_data"]["experiment"], "figure eight, unbiased");
    let tw = b["topics_with_message_count"].as_sequence().unwrap();
    assert_eq!(tw.len(), defs.len());
    for (t, d) in tw.iter().zip(&defs) {
        assert_eq!(t["message_count"], 150);
        assert_eq!(t["topic_metadata"]["name"], d.name);
        assert_eq!(t["topic_metadata"]["type"], d.type_name);
        assert_eq!(t["topic_metadata"]["serialization_format"], "cdr");
        assert_eq!(
            t["topic_metadata"]["type_description_hash"],
            d.hash.as_str()
        );
        let q = t["topic_metadata"]["offered_qos_profiles"]
            .as_sequence()
            .unwrap();
        assert_eq!(q.len(), d.qos.len());
    }

    let r = run_py(&[&"full", &dir]);
    let m = &r["mcap"];
    assert_eq!(r["mcap_file"], "run1_0.mcap");
    assert_eq!(m["profile"], "ros2");
    assert_eq!(m["has_summary"], true);
    // one schema per type, full definition text, ros2msg
    let schemas = m["schemas"].as_array().unwrap();
    assert_eq!(schemas.len(), defs.len());
    for d in &defs {
        let s = schemas.iter().find(|s| s["name"] == d.type_name).unwrap();
        assert_eq!(s["encoding"], "ros2msg");
        assert_eq!(s["data"], d.definition.as_str());
    }
    let channels = m["channels"].as_array().unwrap();
    assert_eq!(channels.len(), defs.len());
    for d in &defs {
        let c = channels.iter().find(|c| c["topic"] == d.name).unwrap();
        assert_eq!(c["message_encoding"], "cdr");
        let s = schemas.iter().find(|s| s["id"] == c["schema_id"]).unwrap();
        assert_eq!(s["name"], d.type_name);
        assert_eq!(
            c["metadata"]["offered_qos_profiles"],
            qos_profiles_to_yaml(&d.qos).as_str()
        );
        assert_eq!(c["metadata"]["topic_type_hash"], d.hash.as_str());
    }
    let st = &m["statistics"];
    assert_eq!(st["message_count"], n);
    assert_eq!(st["channel_count"], defs.len());
    assert_eq!(st["message_start_time"], log_time(0, 0));
    assert_eq!(st["message_end_time"], log_time(7, 149));
    let chunks = m["chunks"].as_array().unwrap();
    assert!(
        chunks.len() > 3,
        "expected several chunks, got {}",
        chunks.len()
    );
    assert_eq!(st["chunk_count"], chunks.len());
    for (i, c) in chunks.iter().enumerate() {
        assert_eq!(c["compression"], "zstd");
        // the first chunk may hold only the schema and channel records (long definitions)
        if i > 0 || c["message_end_time"] != 0 {
            assert!(
                c["message_index_channels"].as_u64().unwrap() > 0,
                "chunk {i}"
            );
        }
    }
    let md = m["metadata_records"].as_array().unwrap();
    assert_eq!(md.len(), 1);
    assert_eq!(md[0]["name"], "rosbag2");
    let ser: serde_yaml::Value =
        serde_yaml::from_str(md[0]["metadata"]["serialized_metadata"].as_str().unwrap()).unwrap();
    assert_eq!(&ser, b);

    // every message of every channel, decoded by mcap_ros2, in file order
    let msgs = m["messages"].as_array().unwrap();
    assert_eq!(msgs.len(), exp.len());
    let mut seq = vec![0u64; defs.len()];
    for (got, (t, lt, pt, json)) in msgs.iter().zip(&exp) {
        seq[*t] += 1;
        assert_eq!(got["topic"], defs[*t].name);
        assert_eq!(got["schema"], defs[*t].type_name);
        assert_eq!(got["log_time"], *lt);
        assert_eq!(got["publish_time"], *pt);
        assert_eq!(got["sequence"], seq[*t]);
        assert_eq!(got["msg"], *json, "{} at {lt}", defs[*t].name);
    }
    // CRC-validating streaming pass over the complete file
    assert_eq!(r["stream"]["error"], Value::Null);
    assert_eq!(r["stream"]["messages"].as_array().unwrap().len(), exp.len());

    // rosbags: bag folder, metadata.yaml, definitions from the bag
    let rb = &r["rosbags"];
    assert_eq!(rb["message_count"], n);
    assert_eq!(rb["start_time"], log_time(0, 0));
    let conns = rb["connections"].as_array().unwrap();
    assert_eq!(conns.len(), defs.len());
    for (c, d) in conns.iter().zip(&defs) {
        assert_eq!(c["topic"], d.name);
        assert_eq!(c["msgtype"], d.type_name);
        assert_eq!(c["msgcount"], 150);
        assert_eq!(c["digest"], d.hash.as_str());
        assert_eq!(c["serialization_format"], "cdr");
        let q = c["offered_qos_profiles"].as_array().unwrap();
        assert_eq!(q.len(), d.qos.len());
        for (qq, dq) in q.iter().zip(&d.qos) {
            assert_eq!(qq["reliability"], dq.reliability.as_str());
            assert_eq!(qq["durability"], dq.durability.as_str());
            assert_eq!(qq["history"], dq.history.as_str());
            assert_eq!(qq["depth"], dq.depth);
            assert_eq!(qq["deadline"][0], dq.deadline.sec);
        }
    }
    let rmsgs = rb["messages"].as_array().unwrap();
    assert_eq!(rmsgs.len(), exp.len());
    for (got, (t, lt, _, json)) in rmsgs.iter().zip(&exp) {
        assert_eq!(got["topic"], defs[*t].name);
        assert_eq!(got["log_time"], *lt);
        assert_eq!(got["msg"], *json, "rosbags: {} at {lt}", defs[*t].name);
    }
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn typed_topics_lz4_and_an_empty_bag() {
    let root = common::scratch("bag_typed");
    let dir = root.join("typed");
    let mut w = BagWriter::create_with(
        &dir,
        BagOptions {
            compression: coop_msgs::bag::Compression::Lz4,
            ..Default::default()
        },
    )
    .unwrap();
    let id = w
        .add_typed_topic::<Clock>("/clock", &[QosProfile::best_effort(1)])
        .unwrap();
    // the registry supplies the hash for add_topic
    let id2 = w
        .add_topic(
            "/chatter",
            "std_msgs/msg/String",
            &coop_msgs::std_msgs::String::definition(),
            "",
        )
        .unwrap();
    for k in 0..10u64 {
        w.write_msg(
            id,
            T0 + k,
            T0 + k,
            &Clock {
                clock: Time::from_nanos(k as i64),
            },
        )
        .unwrap();
        w.write_msg(
            id2,
            T0 + k,
            T0,
            &coop_msgs::std_msgs::String {
                data: format!("{k}"),
            },
        )
        .unwrap();
    }
    w.finish().unwrap();
    let r = run_py(&[&"full", &dir]);
    assert_eq!(r["mcap"]["chunks"][0]["compression"], "lz4");
    let c = r["rosbags"]["connections"].as_array().unwrap();
    assert_eq!(
        c[1]["digest"],
        coop_msgs::std_msgs::String::type_hash().as_str()
    );
    assert_eq!(c[1]["offered_qos_profiles"].as_array().unwrap().len(), 0);
    assert_eq!(r["rosbags"]["messages"][19]["msg"]["data"], "9");

    let empty = root.join("empty");
    let w = BagWriter::create(&empty).unwrap();
    let meta = w.finish().unwrap();
    assert_eq!(meta.message_count, 0);
    let r = run_py(&[&"full", &empty]);
    assert_eq!(r["rosbags"]["message_count"], 0);
    assert_eq!(r["mcap"]["messages"].as_array().unwrap().len(), 0);
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn bad_paths_and_bad_calls_are_clear_errors() {
    let root = common::scratch("bag_err");
    // existing non-empty directory
    std::fs::write(root.join("x"), b"x").unwrap();
    let e = BagWriter::create(&root).err().unwrap();
    assert!(matches!(e, BagError::NotEmpty(_)), "{e}");
    assert!(e.to_string().contains("not empty"));
    // a path below a regular file cannot be created
    let below_file = root.join("x").join("bag");
    let e = BagWriter::create(&below_file).err().unwrap();
    assert!(matches!(e, BagError::Io { .. }), "{e}");
    assert!(
        e.to_string().contains(&below_file.display().to_string()),
        "{e}"
    );
    // an empty existing directory is fine
    let emptydir = root.join("emptydir");
    std::fs::create_dir(&emptydir).unwrap();
    let mut w = BagWriter::create(&emptydir).unwrap();
    let def = Clock::definition();
    w.add_topic("/clock", Clock::TYPE_NAME, &def, "").unwrap();
    assert!(matches!(
        w.add_topic("/clock", Clock::TYPE_NAME, &def, ""),
        Err(BagError::DuplicateTopic(_))
    ));
    assert!(matches!(
        w.add_topic("relative", Clock::TYPE_NAME, &def, ""),
        Err(BagError::BadTopic { .. })
    ));
    assert!(matches!(
        w.add_topic("/c2", "rosgraph_msgs/Clock", &def, ""),
        Err(BagError::BadTopic { .. })
    ));
    let e = w
        .add_topic("/c3", Clock::TYPE_NAME, &def, "- history: sometimes")
        .unwrap_err();
    assert!(e.to_string().contains("offered_qos_profiles"), "{e}");
    assert!(matches!(
        w.add_topic("/c4", Clock::TYPE_NAME, "int32 other", ""),
        Err(BagError::BadTopic { .. })
    ));
    assert!(matches!(
        w.write("/nope", 1, 1, &[0, 1, 0, 0]),
        Err(BagError::UnknownTopic(_))
    ));
    assert!(matches!(
        w.write("/clock", 1, 1, &[0, 1]),
        Err(BagError::BadPayload { len: 2, .. })
    ));
    w.write("/clock", 1, 1, &to_cdr(&Clock::default()).unwrap())
        .unwrap();
    assert_eq!(w.finish().unwrap().message_count, 1);
    let _ = std::fs::remove_dir_all(root);
}

fn stream(path: &Path) -> Value {
    run_py(&[&"stream", &path])
}

fn check_prefix(got: &Value, exp: &[(usize, u64, u64, Value)], defs: &[TopicDef]) -> usize {
    let msgs = got["messages"].as_array().unwrap();
    assert!(msgs.len() <= exp.len());
    for (g, (t, lt, pt, json)) in msgs.iter().zip(exp) {
        assert_eq!(g["topic"], defs[*t].name);
        assert_eq!(g["log_time"], *lt);
        assert_eq!(g["publish_time"], *pt);
        assert_eq!(g["msg"], *json);
    }
    msgs.len()
}

#[test]
fn copies_taken_mid_write_hold_every_flushed_chunk() {
    let root = common::scratch("bag_copy");
    let dir = root.join("live");
    let defs = topics();
    let mut w = BagWriter::create_with(
        &dir,
        BagOptions {
            chunk_size: 64 * 1024,
            flush_interval: std::time::Duration::from_secs(3600),
            ..Default::default()
        },
    )
    .unwrap();
    let ids = add_all(&mut w, &defs);
    let mut exp = write_steps(&mut w, &ids, 0..40);
    w.flush().unwrap();
    let n_flushed = exp.len();
    let snap1 = root.join("snap1.mcap");
    std::fs::copy(w.mcap_path(), &snap1).unwrap();
    // more messages, not flushed: still in the open chunk in memory
    exp.extend(write_steps(&mut w, &ids, 40..45));
    let snap2 = root.join("snap2.mcap");
    std::fs::copy(w.mcap_path(), &snap2).unwrap();
    exp.extend(write_steps(&mut w, &ids, 45..400));
    w.finish().unwrap();

    let s1 = stream(&snap1);
    assert_eq!(check_prefix(&s1, &exp, &defs), n_flushed);
    assert!(
        !s1["error"].is_null(),
        "a file without footer ends in an error"
    );
    let s2 = stream(&snap2);
    assert_eq!(check_prefix(&s2, &exp, &defs), n_flushed);

    // cuts of the finished file at arbitrary offsets: always a clean prefix, and the more
    // file, the more messages
    let full = std::fs::read(dir.join("live_0.mcap")).unwrap();
    let mut last = 0;
    for frac in [0.3, 0.6, 0.9] {
        let cut = root.join(format!("cut{frac}.mcap"));
        std::fs::write(&cut, &full[..(full.len() as f64 * frac) as usize]).unwrap();
        let s = stream(&cut);
        let k = check_prefix(&s, &exp, &defs);
        assert!(k > last, "cut at {frac}: {k} messages");
        assert!(!s["error"].is_null());
        last = k;
    }
    let _ = std::fs::remove_dir_all(root);
}

/// Child side of the crash tests (run by the tests below in a child process; does nothing
/// unless `COOP_BAG_CHILD` is set).
#[test]
#[ignore]
fn child_writer() {
    let Ok(spec) = std::env::var("COOP_BAG_CHILD") else {
        return;
    };
    let (mode, dir) = spec.split_once(':').unwrap();
    let defs = topics();
    let mut w = BagWriter::create_with(
        dir,
        BagOptions {
            chunk_size: 1 << 20,
            flush_interval: std::time::Duration::from_millis(20),
            ..Default::default()
        },
    )
    .unwrap();
    let ids = add_all(&mut w, &defs);
    let mut k = 0u64;
    loop {
        for (t, id) in ids.iter().enumerate() {
            let (cdr, _) = message(t, k);
            let lt = log_time(t, k);
            if let Err(e) = w.write_id(*id, lt, lt - 500, &cdr) {
                println!("write error: {e}");
                return;
            }
        }
        k += 1;
        if k.is_multiple_of(25) {
            if let Err(e) = w.flush() {
                println!("write error: {e}");
                return;
            }
            println!("flushed {}", w.message_count());
        }
        if mode == "slow" {
            std::thread::sleep(std::time::Duration::from_micros(200));
        }
    }
}

fn spawn_child(mode: &str, dir: &Path, shell_prefix: Option<&str>) -> std::process::Child {
    let exe = std::env::current_exe().unwrap();
    let mut cmd = match shell_prefix {
        None => Command::new(&exe),
        Some(prefix) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("{prefix}; exec \"$0\" \"$@\""))
                .arg(&exe);
            c
        }
    };
    cmd.args([
        "--ignored",
        "--exact",
        "bag::child_writer",
        "--nocapture",
        "--test-threads=1",
    ])
    .env("COOP_BAG_CHILD", format!("{mode}:{}", dir.display()))
    .stdout(Stdio::piped())
    .stderr(Stdio::inherit());
    cmd.spawn().unwrap()
}

#[test]
fn a_sigkilled_writer_leaves_every_complete_chunk_readable() {
    let root = common::scratch("bag_kill");
    let dir = root.join("killed");
    let mut child = spawn_child("slow", &dir, None);
    let out = child.stdout.take().unwrap();
    let mut flushed = 0usize;
    for line in BufReader::new(out).lines() {
        let line = line.unwrap();
        if let Some(n) = line.strip_prefix("flushed ") {
            flushed = n.trim().parse().unwrap();
            if flushed >= 2000 {
                break;
            }
        }
        assert!(!line.starts_with("write error"), "{line}");
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(flushed >= 2000);
    assert!(!dir.join("metadata.yaml").exists());
    let mcap: PathBuf = dir.join("killed_0.mcap");
    let s = stream(&mcap);
    let defs = topics();
    // the expected stream: step-major over topics, as the child writes it
    let n = s["messages"].as_array().unwrap().len();
    let steps = n.div_ceil(defs.len()) as u64;
    let mut exp = Vec::new();
    for k in 0..steps {
        for t in 0..defs.len() {
            let (_, json) = message(t, k);
            exp.push((t, log_time(t, k), log_time(t, k) - 500, json));
        }
    }
    let k = check_prefix(&s, &exp, &defs);
    assert!(
        k >= flushed,
        "{k} messages readable, {flushed} were flushed before the kill"
    );
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn a_full_disk_is_reported_not_swallowed() {
    let root = common::scratch("bag_full_disk");
    let dir = root.join("small");
    // RLIMIT_FSIZE of 256 KiB (1024-byte blocks in bash, 512 in dash: 128..256 KiB), with
    // SIGXFSZ ignored so writes fail with EFBIG instead of killing the child
    let mut child = spawn_child("fast", &dir, Some("trap '' XFSZ; ulimit -f 256"));
    let out = child.stdout.take().unwrap();
    let mut error = None;
    for line in BufReader::new(out).lines() {
        let line = line.unwrap();
        if let Some(e) = line.strip_prefix("write error: ") {
            error = Some(e.to_string());
            break;
        }
    }
    let _ = child.kill();
    child.wait().unwrap();
    let e = error.expect("the child reported no write error");
    assert!(e.contains("small_0.mcap"), "error names the file: {e}");
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn chunks_reach_the_file_after_flush_interval_without_explicit_flushes() {
    let root = common::scratch("bag_interval");
    let dir = root.join("timed");
    let defs = topics();
    let mut w = BagWriter::create_with(
        &dir,
        BagOptions {
            chunk_size: 1 << 30, // never by size
            flush_interval: std::time::Duration::from_millis(500),
            ..Default::default()
        },
    )
    .unwrap();
    let ids = add_all(&mut w, &defs);
    let mut exp = write_steps(&mut w, &ids, 0..3);
    let snap0 = root.join("snap0.mcap");
    std::fs::copy(w.mcap_path(), &snap0).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(600));
    // the first write after the interval finishes the chunk, itself included
    exp.extend(write_steps(&mut w, &ids, 3..4));
    let snap1 = root.join("snap1.mcap");
    std::fs::copy(w.mcap_path(), &snap1).unwrap();
    exp.extend(write_steps(&mut w, &ids, 4..5));
    assert!(!w.flush_if_due().unwrap(), "just flushed, not due yet");
    std::thread::sleep(std::time::Duration::from_millis(600));
    assert!(w.flush_if_due().unwrap());
    let snap2 = root.join("snap2.mcap");
    std::fs::copy(w.mcap_path(), &snap2).unwrap();
    w.finish().unwrap();

    assert_eq!(check_prefix(&stream(&snap0), &exp, &defs), 0);
    assert_eq!(
        check_prefix(&stream(&snap1), &exp, &defs),
        3 * defs.len() + 1
    );
    assert_eq!(check_prefix(&stream(&snap2), &exp, &defs), 5 * defs.len());
    let _ = std::fs::remove_dir_all(root);
}

//! Every message type against the official ROS 2 Jazzy interface files, its definition text,
//! its RIHS01 hash, CDR round trips, and an independent Python decoder (mcap_ros2 + rosbags).

use crate::common;

use std::collections::BTreeSet;
use std::process::Command;

use coop_msgs::schema::{parse_definition, parse_msg, split_type_name, DELIMITER};
use coop_msgs::{all_types, find_type, RosMessage};

/// Path of the official `.msg` in the venv, None for types the venv does not ship.
fn official(name: &str) -> Option<std::path::PathBuf> {
    let (pkg, ty) = split_type_name(name).unwrap();
    if pkg == "coop_msgs" || pkg == "tf2_msgs" {
        return None; // ours; tf2_msgs is checked against rosbags' Jazzy store (python test)
    }
    let p = common::venv().join(format!("share/{pkg}/msg/{ty}.msg"));
    assert!(
        p.exists(),
        "official interface file {} missing from the venv",
        p.display()
    );
    Some(p)
}

#[test]
fn embedded_texts_equal_the_official_files() {
    let mut checked = 0;
    for t in all_types() {
        if let Some(p) = official(t.name) {
            let text = std::fs::read_to_string(&p).unwrap();
            assert_eq!(
                t.msg_text,
                text,
                "{}: embedded text differs from {}",
                t.name,
                p.display()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 34, "official types checked");
}

#[test]
fn rust_fields_match_the_msg_files_in_order() {
    for t in all_types() {
        let (pkg, ty) = split_type_name(t.name).unwrap();
        // parse the official file when there is one, else the embedded text
        let text = match official(t.name) {
            Some(p) => std::fs::read_to_string(p).unwrap(),
            None => t.msg_text.to_string(),
        };
        let spec = parse_msg(pkg, ty, &text).unwrap_or_else(|e| panic!("{}: {e}", t.name));
        let want: Vec<(String, String)> = spec.field_signature();
        let have: Vec<(String, String)> = (t.fields)()
            .iter()
            .map(|(n, ty)| (n.to_string(), ty.to_string()))
            .collect();
        assert_eq!(have, want, "{}: Rust fields differ from the .msg", t.name);
        assert!(!want.is_empty(), "{}", t.name);
    }
}

#[test]
fn declared_constants_match_the_msg_files() {
    use coop_msgs::diagnostic_msgs::DiagnosticStatus;
    use coop_msgs::msg::TeamStatus;
    use coop_msgs::rcl_interfaces::Log;
    use coop_msgs::visualization_msgs::Marker;
    let cases: [(&str, &[(&str, i64)]); 4] = [
        (DiagnosticStatus::TYPE_NAME, DiagnosticStatus::CONSTANTS),
        (Log::TYPE_NAME, Log::CONSTANTS),
        (TeamStatus::TYPE_NAME, TeamStatus::CONSTANTS),
        (Marker::TYPE_NAME, Marker::CONSTANTS),
    ];
    for (name, consts) in cases {
        let t = find_type(name).unwrap();
        let (p, n) = split_type_name(name).unwrap();
        let spec = parse_msg(p, n, t.msg_text).unwrap();
        let got: Vec<(String, i64)> = spec
            .constants
            .iter()
            .map(|c| (c.name.clone(), c.value.parse().unwrap()))
            .collect();
        let want: Vec<(String, i64)> = consts.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        assert_eq!(got, want, "{name}");
    }
    // every type with constants in its text has them declared in Rust (the four above)
    for t in all_types() {
        let (p, n) = split_type_name(t.name).unwrap();
        let spec = parse_msg(p, n, t.msg_text).unwrap();
        if !spec.constants.is_empty() {
            assert!(
                cases.iter().any(|(c, _)| *c == t.name),
                "{} has constants",
                t.name
            );
        }
    }
}

/// The transitive closure of nested types of `name`, from the registry texts.
fn closure(name: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut q = vec![name.to_string()];
    while let Some(n) = q.pop() {
        let t = find_type(&n).unwrap_or_else(|| panic!("unregistered nested type {n}"));
        let (p, ty) = split_type_name(t.name).unwrap();
        for d in parse_msg(p, ty, t.msg_text).unwrap().dependencies() {
            if out.insert(d.clone()) {
                q.push(d);
            }
        }
    }
    out
}

#[test]
fn definitions_parse_back_to_the_same_types() {
    for t in all_types() {
        let def = (t.definition)();
        assert!(def.starts_with(t.msg_text), "{}: root text first", t.name);
        assert!(
            !def.contains("/msg/"),
            "{}: pkg/msg/Type in the definition",
            t.name
        );
        for (i, l) in def.lines().enumerate() {
            if l.starts_with("====") {
                assert_eq!(l, DELIMITER, "{} line {}", t.name, i + 1);
                assert_eq!(DELIMITER.len(), 80);
            }
        }
        let specs = parse_definition(t.name, &def).unwrap_or_else(|e| panic!("{}: {e}", t.name));
        let (p, n) = split_type_name(t.name).unwrap();
        assert_eq!((specs[0].package.as_str(), specs[0].name.as_str()), (p, n));
        let listed: BTreeSet<String> = specs[1..]
            .iter()
            .map(|s| format!("{}/{}", s.package, s.name))
            .collect();
        assert_eq!(listed.len(), specs.len() - 1, "{}: each type once", t.name);
        assert_eq!(listed, closure(t.name), "{}: nested types", t.name);
        for s in &specs {
            let key = format!("{}/{}", s.package, s.name);
            let reg = find_type(&key).unwrap();
            let (rp, rn) = split_type_name(reg.name).unwrap();
            assert_eq!(
                *s,
                parse_msg(rp, rn, reg.msg_text).unwrap(),
                "{}: section {key} differs",
                t.name
            );
            // every section's fields = that Rust type's fields
            let f: Vec<(String, String)> = (reg.fields)()
                .iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect();
            assert_eq!(s.field_signature(), f, "{}: {key}", t.name);
        }
    }
}

#[test]
fn known_definition_text_of_pose_stamped() {
    use coop_msgs::geometry_msgs::PoseStamped;
    let d = PoseStamped::definition();
    let headers: Vec<&str> = d.lines().filter(|l| l.starts_with("MSG: ")).collect();
    // rosbag2 order: depth first over sorted dependencies
    assert_eq!(
        headers,
        [
            "MSG: geometry_msgs/Pose",
            "MSG: geometry_msgs/Point",
            "MSG: geometry_msgs/Quaternion",
            "MSG: std_msgs/Header",
            "MSG: builtin_interfaces/Time"
        ]
    );
    assert!(d.contains(&format!("\n\n{DELIMITER}\nMSG: geometry_msgs/Pose\n")));
}

fn official_hash(name: &str) -> Option<String> {
    let (pkg, ty) = split_type_name(name).unwrap();
    let p = official(name)?.with_file_name(format!("{ty}.json"));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let want = format!("{pkg}/msg/{ty}");
    j["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == want.as_str())
        .map(|h| h["hash_string"].as_str().unwrap().to_string())
}

#[test]
fn type_hashes_equal_rosidl_generated_ones() {
    let mut n = 0;
    for t in all_types() {
        if let Some(h) = official_hash(t.name) {
            assert_eq!((t.type_hash)(), h, "{}", t.name);
            n += 1;
        }
    }
    assert_eq!(n, 34);
}

#[test]
fn samples_cover_every_type_and_round_trip() {
    let samples = common::samples();
    let names: BTreeSet<&str> = samples.iter().map(|s| s.type_name).collect();
    let all: BTreeSet<&str> = all_types().iter().map(|t| t.name).collect();
    assert_eq!(names, all);
    for s in &samples {
        assert_eq!(&s.cdr[..4], &[0, 1, 0, 0], "{}", s.type_name);
        assert!((s.round_trip)(&s.cdr, &s.json), "{}", s.type_name);
    }
}

#[test]
fn cdr_layout_of_a_wrench_stamped_by_hand() {
    use coop_msgs::geometry_msgs::WrenchStamped;
    let mut m = WrenchStamped::default();
    m.header.stamp.sec = 2;
    m.header.stamp.nanosec = 3;
    m.header.frame_id = "ab".into();
    m.wrench.force.x = 1.0;
    m.wrench.torque.z = -1.0;
    let b = coop_msgs::to_cdr(&m).unwrap();
    let mut e = vec![
        0u8, 1, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0,
    ];
    e.push(0); // the body is at offset 15: one pad byte aligns the first float64 to 16
    let mut want = e;
    for v in [1.0f64, 0.0, 0.0, 0.0, 0.0, -1.0] {
        want.extend(v.to_le_bytes());
    }
    assert_eq!(b, want);
}

#[test]
fn an_independent_decoder_agrees() {
    let samples = common::samples();
    let input: Vec<serde_json::Value> = samples
        .iter()
        .map(|s| {
            serde_json::json!({
                "type": s.type_name,
                "definition": s.definition,
                "cdr_hex": s.cdr.iter().map(|b| format!("{b:02x}")).collect::<String>(),
            })
        })
        .collect();
    let dir = common::scratch("cdr_check");
    let inp = dir.join("in.json");
    std::fs::write(&inp, serde_json::to_vec(&input).unwrap()).unwrap();
    let out = Command::new(common::python())
        .arg(common::script("msgs_cdr_check.py"))
        .arg(&inp)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "msgs_cdr_check.py failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let res: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(res.len(), samples.len());
    let mut hashes_checked = 0;
    let mut rclpy_checked = 0;
    for (s, r) in samples.iter().zip(&res) {
        assert_eq!(r["type"], s.type_name);
        assert_eq!(
            r["mcap_ros2"], s.json,
            "{}: mcap_ros2 decoded differently",
            s.type_name
        );
        assert_eq!(
            r["rosbags"], s.json,
            "{}: rosbags decoded differently",
            s.type_name
        );
        assert_eq!(
            r["rosbags_cdr_hex"],
            input_hex(s),
            "{}: rosbags re-serializes to other bytes",
            s.type_name
        );
        assert_eq!(
            r["rosbags_hash"],
            s.type_hash.as_str(),
            "{}: RIHS01",
            s.type_name
        );
        let consts = r["rosbags_constants"].as_object().unwrap();
        let want: &[(&str, i64)] = match s.type_name {
            "diagnostic_msgs/msg/DiagnosticStatus" => {
                coop_msgs::diagnostic_msgs::DiagnosticStatus::CONSTANTS
            }
            "rcl_interfaces/msg/Log" => coop_msgs::rcl_interfaces::Log::CONSTANTS,
            "coop_msgs/msg/TeamStatus" => coop_msgs::msg::TeamStatus::CONSTANTS,
            "visualization_msgs/msg/Marker" => coop_msgs::visualization_msgs::Marker::CONSTANTS,
            _ => &[],
        };
        assert_eq!(consts.len(), want.len(), "{}: constants", s.type_name);
        for (n, v) in want {
            assert_eq!(consts[*n], *v, "{}: constant {n}", s.type_name);
        }
        hashes_checked += 1;
        if !r["rclpy"].is_null() {
            assert_eq!(
                r["rclpy"], s.json,
                "{}: rclpy decoded differently",
                s.type_name
            );
            // what Fast DDS writes (its padding bytes are not zeroed, and it pads before an
            // empty float64 sequence) decodes in Rust to the same value
            let hex = r["rclpy_cdr_hex"].as_str().unwrap();
            let bytes: Vec<u8> = (0..hex.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                .collect();
            assert!(
                (s.round_trip)(&bytes, &s.json),
                "{}: Rust decodes rclpy's bytes differently",
                s.type_name
            );
            rclpy_checked += 1;
        }
    }
    // every official type the venv ships as a Python package (all but tf2_msgs)
    assert_eq!(rclpy_checked, 34);
    assert_eq!(hashes_checked, 39);
    // tf2_msgs is not in the venv's share/: its field list and text come from rosbags' store
    let tf = res
        .iter()
        .find(|r| r["type"] == "tf2_msgs/msg/TFMessage")
        .unwrap();
    assert_eq!(
        tf["jazzy_store_hash"],
        coop_msgs::tf2_msgs::TFMessage::type_hash().as_str()
    );
    let _ = std::fs::remove_dir_all(dir);
}

fn input_hex(s: &common::Sample) -> String {
    s.cdr.iter().map(|b| format!("{b:02x}")).collect()
}

//! Shared test helpers: the venv with the independent references, and one non-trivial sample
//! value of every message type.
#![allow(dead_code)]

use std::path::PathBuf;

use coop_msgs::builtin_interfaces::{Duration, Time};
use coop_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use coop_msgs::geometry_msgs::*;
use coop_msgs::msg::{GraspEstimate, InternalWrench, InternalWrenchArray, TeamStatus};
use coop_msgs::nav_msgs::Odometry;
use coop_msgs::rcl_interfaces::Log;
use coop_msgs::rosgraph_msgs::Clock;
use coop_msgs::sensor_msgs::{CompressedImage, JointState};
use coop_msgs::std_msgs::{ColorRGBA, Header, String as RosString};
use coop_msgs::tf2_msgs::TFMessage;
use coop_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use coop_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use coop_msgs::{to_cdr, RosMessage};

pub use coop_test_support::venv;
/// The Python venv's python (rclpy's .msg files, mcap, mcap-ros2-support, rosbags); fails when it is
/// missing.
pub use coop_test_support::venv_python as python;

/// `tests/python/<name>` in the workspace.
pub fn script(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/python")
        .join(name);
    assert!(p.exists(), "missing helper script {}", p.display());
    p
}

/// A unique scratch directory under the system temp dir.
pub fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "coop_msgs_{tag}_{}_{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One encoded sample.
pub struct Sample {
    pub type_name: &'static str,
    pub definition: String,
    pub type_hash: String,
    pub cdr: Vec<u8>,
    /// serde_json of the Rust value (field names = ROS names).
    pub json: serde_json::Value,
    /// Re-decodes `cdr` with the Rust type and compares with the original.
    pub round_trip: fn(&[u8], &serde_json::Value) -> bool,
}

fn rt<T: RosMessage>(bytes: &[u8], json: &serde_json::Value) -> bool {
    let v: T = coop_msgs::from_cdr(bytes).expect("from_cdr");
    serde_json::to_value(&v).unwrap() == *json
}

pub fn sample<T: RosMessage>(m: T) -> Sample {
    Sample {
        type_name: T::TYPE_NAME,
        definition: T::definition(),
        type_hash: T::type_hash(),
        cdr: to_cdr(&m).unwrap(),
        json: serde_json::to_value(&m).unwrap(),
        round_trip: rt::<T>,
    }
}

pub fn time(s: i32, ns: u32) -> Time {
    Time {
        sec: s,
        nanosec: ns,
    }
}

pub fn header(s: i32, frame: &str) -> Header {
    Header {
        stamp: time(s, 123_456_789),
        frame_id: frame.into(),
    }
}

pub fn v3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

pub fn wrench(k: f64) -> Wrench {
    Wrench {
        force: v3(1.5 * k, -2.25 * k, 3.0e-3 * k),
        torque: v3(-0.125 * k, 0.5 * k, 1e10 * k),
    }
}

pub fn pose(k: f64) -> Pose {
    Pose {
        position: Point {
            x: 0.39 * k,
            y: -0.24,
            z: 1.0 / 3.0,
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0436,
            w: 0.999,
        },
    }
}

pub fn twist(k: f64) -> Twist {
    Twist {
        linear: v3(0.078 * k, -0.01, 0.0),
        angular: v3(0.0, 0.0, -0.2 * k),
    }
}

pub fn cov(k: f64) -> [f64; 36] {
    let mut c = [0.0; 36];
    for (i, x) in c.iter_mut().enumerate() {
        *x = i as f64 * 0.5 * k - 3.0;
    }
    c
}

pub fn tfs(child: &str, k: f64) -> TransformStamped {
    TransformStamped {
        header: header(7, "world"),
        child_frame_id: child.into(),
        transform: Transform {
            translation: v3(k, -k, 0.25),
            rotation: Quaternion {
                x: 0.5,
                y: -0.5,
                z: 0.5,
                w: 0.5,
            },
        },
    }
}

pub fn iw(i: u32) -> InternalWrench {
    InternalWrench {
        header: header(40, "object"),
        arm_id: i,
        arm_name: format!("arm{i}"),
        grasp_point: Point {
            x: 0.39 * i as f64,
            y: -0.24,
            z: 0.0,
        },
        internal: wrench(i as f64),
        external: wrench(-0.5 * i as f64),
        measured: wrench(0.25),
    }
}

/// Colours exact in float32 (the JSON of every decoder then agrees digit for digit).
pub fn color(k: f32) -> ColorRGBA {
    ColorRGBA {
        r: 0.25 * k,
        g: 0.5,
        b: 0.125 * k,
        a: 1.0,
    }
}

pub fn compressed_image() -> CompressedImage {
    CompressedImage {
        header: header(44, "camera"),
        format: "png".into(),
        data: vec![0x89, b'P', b'N', b'G', 0, 255],
    }
}

pub fn mesh_file() -> MeshFile {
    MeshFile {
        filename: "frame.stl".into(),
        data: b"solid frame".to_vec(),
    }
}

/// A marker with every field set (arrays of two and more, nested types, a texture and a mesh).
pub fn marker(id: i32) -> Marker {
    Marker {
        header: header(45, "object"),
        ns: "internal_force".into(),
        id,
        r#type: Marker::ARROW,
        action: Marker::ADD,
        pose: pose(1.0),
        scale: v3(0.015, 0.03, 0.04),
        color: color(2.0),
        lifetime: Duration {
            sec: 0,
            nanosec: 500_000_000,
        },
        frame_locked: true,
        points: vec![
            Point {
                x: 0.39,
                y: -0.24,
                z: 0.0,
            },
            Point {
                x: 0.41,
                y: -0.25,
                z: 0.01,
            },
        ],
        colors: vec![color(1.0), color(3.0)],
        texture_resource: "embedded://grid".into(),
        texture: compressed_image(),
        uv_coordinates: vec![
            UVCoordinate { u: 0.0, v: 0.5 },
            UVCoordinate { u: 1.0, v: 0.25 },
        ],
        text: "f_int,1".into(),
        mesh_resource: "embedded://frame".into(),
        mesh_file: mesh_file(),
        mesh_use_embedded_materials: true,
    }
}

/// One sample of every registered type (the tests check the coverage).
pub fn samples() -> Vec<Sample> {
    vec![
        sample(time(1_700_000_000, 999_999_999)),
        sample(Duration {
            sec: -3,
            nanosec: 5,
        }),
        sample(header(12, "armI_ft_sensor")),
        sample(RosString {
            data: "héllo, wörld".into(),
        }),
        sample(color(1.0)),
        sample(v3(1.0, -2.0, 3.5)),
        sample(Point {
            x: f64::MAX,
            y: f64::MIN_POSITIVE,
            z: -0.0,
        }),
        sample(Quaternion {
            x: 0.1,
            y: 0.2,
            z: 0.3,
            w: 0.927,
        }),
        sample(pose(1.0)),
        sample(PoseStamped {
            header: header(3, "object"),
            pose: pose(2.0),
        }),
        sample(twist(1.0)),
        sample(TwistStamped {
            header: header(4, "platform1"),
            twist: twist(-1.0),
        }),
        sample(wrench(1.0)),
        sample(WrenchStamped {
            header: header(5, "arm2_ft_sensor"),
            wrench: wrench(2.0),
        }),
        sample(tfs("x", 1.0).transform),
        sample(tfs("arm1_flange", 2.0)),
        sample(PoseWithCovariance {
            pose: pose(3.0),
            covariance: cov(1.0),
        }),
        sample(TwistWithCovariance {
            twist: twist(3.0),
            covariance: cov(-2.0),
        }),
        sample(Accel {
            linear: v3(9.81, 0.0, -1.0),
            angular: v3(0.1, 0.2, 0.3),
        }),
        sample(AccelStamped {
            header: header(6, "object"),
            accel: Accel {
                linear: v3(1.0, 2.0, 3.0),
                angular: v3(-1.0, -2.0, -3.0),
            },
        }),
        sample(JointState {
            header: header(8, ""),
            name: (1..=7).map(|j| format!("arm1_joint{j}")).collect(),
            position: vec![0.1, -0.2, 0.3, -1.2, 0.5, 0.6, -0.7],
            velocity: vec![0.0; 7],
            effort: vec![],
        }),
        sample(compressed_image()),
        sample(JointTrajectory {
            header: header(9, "arm1_base"),
            joint_names: vec!["a".into(), "bb".into(), "ccc".into()],
            points: vec![
                JointTrajectoryPoint {
                    positions: vec![1.0, 2.0, 3.0],
                    velocities: vec![0.1, 0.2, 0.3],
                    accelerations: vec![-1.0, -2.0, -3.0],
                    effort: vec![],
                    time_from_start: Duration {
                        sec: 0,
                        nanosec: 1_000_000,
                    },
                },
                JointTrajectoryPoint::default(),
            ],
        }),
        sample(JointTrajectoryPoint {
            positions: vec![0.5],
            velocities: vec![],
            accelerations: vec![2.5, 3.5],
            effort: vec![4.0],
            time_from_start: Duration { sec: 2, nanosec: 3 },
        }),
        sample(Odometry {
            header: header(10, "world"),
            child_frame_id: "platform2".into(),
            pose: PoseWithCovariance {
                pose: pose(-1.0),
                covariance: cov(0.5),
            },
            twist: TwistWithCovariance {
                twist: twist(0.5),
                covariance: cov(3.0),
            },
        }),
        sample(TFMessage {
            transforms: vec![tfs("platform1", 1.0), tfs("object", -2.0)],
        }),
        sample(Clock {
            clock: time(40, 1_000_000),
        }),
        sample(KeyValue {
            key: "joint".into(),
            value: "3".into(),
        }),
        sample(DiagnosticStatus {
            level: DiagnosticStatus::ERROR,
            name: "arm3/limits".into(),
            message: "joint 4 at its limit".into(),
            hardware_id: "arm3".into(),
            values: vec![KeyValue {
                key: "q4".into(),
                value: "2.0944".into(),
            }],
        }),
        sample(DiagnosticArray {
            header: header(11, ""),
            status: vec![
                DiagnosticStatus {
                    level: DiagnosticStatus::WARN,
                    name: "n".into(),
                    ..Default::default()
                },
                DiagnosticStatus::default(),
            ],
        }),
        sample(Log {
            stamp: time(12, 13),
            level: Log::WARN,
            name: "arm1.controller".into(),
            msg: "late input".into(),
            file: "arm.rs".into(),
            function: "step".into(),
            line: 321,
        }),
        sample(UVCoordinate { u: 0.75, v: 0.125 }),
        sample(mesh_file()),
        sample(marker(3)),
        sample(MarkerArray {
            markers: vec![
                marker(1),
                Marker {
                    header: header(46, "world"),
                    ns: "actual_path".into(),
                    r#type: Marker::LINE_STRIP,
                    ..Default::default()
                },
            ],
        }),
        sample(iw(4)),
        sample(InternalWrenchArray {
            header: header(41, "object"),
            arms: (1..=4).map(iw).collect(),
        }),
        sample(GraspEstimate {
            header: header(42, "object"),
            arm_id: 3,
            arm_name: "arm3".into(),
            rho: Point {
                x: -0.39,
                y: -0.28,
                z: 0.0,
            },
            eta: Quaternion::default(),
            converged: true,
            residual: 1e-6,
        }),
        sample(TeamStatus {
            header: header(43, ""),
            state: TeamStatus::HOLDING,
            reason: "trajectory finished".into(),
            arm_names: (1..=4).map(|i| format!("arm{i}")).collect(),
            arm_ready: vec![true, true, false, true],
            arm_fault: vec![false, false, true, false],
        }),
    ]
}

//! coop_msgs: the ROS 2 messages the cooperative-manipulation suite sends and reads.
//!
//! * Rust types for a subset of ROS 2 Jazzy `common_interfaces` (plus `tf2_msgs/TFMessage`,
//!   `rcl_interfaces/Log`) and this suite's own messages (`coop_msgs/msg/*`, defined in
//!   `msgs/msg/*.msg`). Modules mirror ROS packages: [`geometry_msgs::WrenchStamped`],
//!   our own under [`msg`]. Field names and order are exactly the `.msg` ones, so serde with
//!   [`cdr::to_cdr`] gives the bytes ROS 2 puts on the wire.
//! * [`RosMessage`]: type name (`geometry_msgs/msg/WrenchStamped`), the embedded `.msg` text,
//!   the complete `ros2msg` definition (MCAP schema, as rosbag2 writes it) and the RIHS01 type
//!   hash; [`all_types`] lists every type for tooling.
//! * [`schema`]: parser of `.msg` / `ros2msg` texts, definition builder, RIHS01 hashing.
//! * `bag` (feature `bag`): a rosbag2 bag folder writer (MCAP storage) as `ros2 bag record -s mcap`.

pub mod big_array;
pub mod cdr;
pub mod errors;
mod macros;
pub mod schema;
pub mod sha256;

pub mod builtin_interfaces;
pub mod diagnostic_msgs;
pub mod geometry_msgs;
pub mod msg;
pub mod nav_msgs;
pub mod rcl_interfaces;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod trajectory_msgs;
pub mod visualization_msgs;

#[cfg(feature = "bag")]
pub mod bag;

pub use cdr::{from_cdr, to_cdr, to_cdr_into};
pub use errors::{CdrError, SchemaError};

use serde::{de::DeserializeOwned, Serialize};

/// A ROS 2 message type.
pub trait RosMessage:
    Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq + Default
{
    /// Full ROS 2 type name, e.g. `geometry_msgs/msg/WrenchStamped`.
    const TYPE_NAME: &'static str;
    /// The type's own `.msg` text, verbatim (comments included), as installed by ROS.
    const MSG_TEXT: &'static str;
    /// `(field name, canonical .msg type)` in declaration (= CDR) order, as this Rust type
    /// declares them. Nested types are written `pkg/Type`.
    fn fields() -> &'static [(&'static str, &'static str)];
    /// Complete `ros2msg` definition (the MCAP schema text): own text, then each nested type
    /// (transitively, once) after a line of 80 `=` and `MSG: pkg/Type`.
    fn definition() -> String {
        definition_of(Self::TYPE_NAME).unwrap_or_else(|e| {
            unreachable!("registry is complete (tested): {}: {e}", Self::TYPE_NAME)
        })
    }
    /// RIHS01 type hash (REP 2011), as rosbag2 stores in `type_description_hash`.
    fn type_hash() -> String {
        type_hash_of(Self::TYPE_NAME).unwrap_or_else(|e| {
            unreachable!("registry is complete (tested): {}: {e}", Self::TYPE_NAME)
        })
    }
}

/// Registry entry for one message type.
#[derive(Clone, Copy)]
pub struct TypeInfo {
    /// `pkg/msg/Type`.
    pub name: &'static str,
    /// The `.msg` text.
    pub msg_text: &'static str,
    /// Field list the Rust type declares.
    pub fields: fn() -> &'static [(&'static str, &'static str)],
    /// Complete `ros2msg` definition.
    pub definition: fn() -> String,
    /// RIHS01 type hash.
    pub type_hash: fn() -> String,
}

impl std::fmt::Debug for TypeInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TypeInfo")
            .field("name", &self.name)
            .finish()
    }
}

macro_rules! registry {
    ($($t:ty),* $(,)?) => {
        static ALL_TYPES: &[TypeInfo] = &[$(TypeInfo {
            name: <$t as RosMessage>::TYPE_NAME,
            msg_text: <$t as RosMessage>::MSG_TEXT,
            fields: <$t as RosMessage>::fields,
            definition: <$t as RosMessage>::definition,
            type_hash: <$t as RosMessage>::type_hash,
        }),*];
    };
}

registry![
    builtin_interfaces::Time,
    builtin_interfaces::Duration,
    std_msgs::Header,
    std_msgs::String,
    std_msgs::ColorRGBA,
    geometry_msgs::Vector3,
    geometry_msgs::Point,
    geometry_msgs::Quaternion,
    geometry_msgs::Pose,
    geometry_msgs::PoseStamped,
    geometry_msgs::Twist,
    geometry_msgs::TwistStamped,
    geometry_msgs::Wrench,
    geometry_msgs::WrenchStamped,
    geometry_msgs::Transform,
    geometry_msgs::TransformStamped,
    geometry_msgs::PoseWithCovariance,
    geometry_msgs::TwistWithCovariance,
    geometry_msgs::Accel,
    geometry_msgs::AccelStamped,
    sensor_msgs::JointState,
    sensor_msgs::CompressedImage,
    trajectory_msgs::JointTrajectory,
    trajectory_msgs::JointTrajectoryPoint,
    nav_msgs::Odometry,
    tf2_msgs::TFMessage,
    rosgraph_msgs::Clock,
    diagnostic_msgs::KeyValue,
    diagnostic_msgs::DiagnosticStatus,
    diagnostic_msgs::DiagnosticArray,
    rcl_interfaces::Log,
    visualization_msgs::UVCoordinate,
    visualization_msgs::MeshFile,
    visualization_msgs::Marker,
    visualization_msgs::MarkerArray,
    msg::InternalWrench,
    msg::InternalWrenchArray,
    msg::GraspEstimate,
    msg::TeamStatus,
];

/// Every message type of this crate.
pub fn all_types() -> &'static [TypeInfo] {
    ALL_TYPES
}

/// Looks a type up by `pkg/msg/Type` or `pkg/Type`.
pub fn find_type(name: &str) -> Option<&'static TypeInfo> {
    let (p, n) = schema::split_type_name(name).ok()?;
    ALL_TYPES.iter().find(|t| {
        schema::split_type_name(t.name)
            .map(|(tp, tn)| tp == p && tn == n)
            .unwrap_or(false)
    })
}

fn registry_text(pkg_type: &str) -> Option<&'static str> {
    find_type(pkg_type).map(|t| t.msg_text)
}

/// Complete `ros2msg` definition of a registered type (`pkg/msg/Type` or `pkg/Type`).
pub fn definition_of(name: &str) -> Result<String, SchemaError> {
    schema::full_definition(name, &registry_text)
}

/// RIHS01 type hash of a registered type.
pub fn type_hash_of(name: &str) -> Result<String, SchemaError> {
    schema::type_hash(name, &registry_text)
}

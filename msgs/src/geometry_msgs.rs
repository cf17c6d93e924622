//! `geometry_msgs`: points, poses, twists, wrenches, transforms (SI units; (linear; angular)).

use crate::macros::ros_message;
use crate::std_msgs::Header;

macro_rules! vec3_type {
    ($(#[$m:meta])* $name:ident, $tn:literal, $file:literal) => {
        ros_message! {
            $(#[$m])*
            pub struct $name ($tn, include_str!($file), derive_default) {
                pub x: f64 = "float64",
                pub y: f64 = "float64",
                pub z: f64 = "float64",
            }
        }
        impl $name {
            /// From components.
            pub fn new(x: f64, y: f64, z: f64) -> Self {
                Self { x, y, z }
            }
        }
    };
}

vec3_type!(
    /// `geometry_msgs/msg/Vector3`.
    Vector3, "geometry_msgs/msg/Vector3", "../interfaces/geometry_msgs/msg/Vector3.msg"
);
vec3_type!(
    /// `geometry_msgs/msg/Point`.
    Point, "geometry_msgs/msg/Point", "../interfaces/geometry_msgs/msg/Point.msg"
);

ros_message! {
    /// `geometry_msgs/msg/Quaternion` (ROS order x, y, z, w). `Default` is the identity, as the
    /// `.msg` default values say (`w 1`).
    pub struct Quaternion ("geometry_msgs/msg/Quaternion",
        include_str!("../interfaces/geometry_msgs/msg/Quaternion.msg"), custom_default) {
        pub x: f64 = "float64",
        pub y: f64 = "float64",
        pub z: f64 = "float64",
        pub w: f64 = "float64",
    }
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

ros_message! {
    /// `geometry_msgs/msg/Pose`.
    pub struct Pose ("geometry_msgs/msg/Pose",
        include_str!("../interfaces/geometry_msgs/msg/Pose.msg"), derive_default) {
        pub position: Point = "geometry_msgs/Point",
        pub orientation: Quaternion = "geometry_msgs/Quaternion",
    }
}

ros_message! {
    /// `geometry_msgs/msg/PoseStamped`.
    pub struct PoseStamped ("geometry_msgs/msg/PoseStamped",
        include_str!("../interfaces/geometry_msgs/msg/PoseStamped.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub pose: Pose = "geometry_msgs/Pose",
    }
}

ros_message! {
    /// `geometry_msgs/msg/Twist`: (linear; angular) velocity.
    pub struct Twist ("geometry_msgs/msg/Twist",
        include_str!("../interfaces/geometry_msgs/msg/Twist.msg"), derive_default) {
        pub linear: Vector3 = "geometry_msgs/Vector3",
        pub angular: Vector3 = "geometry_msgs/Vector3",
    }
}

ros_message! {
    /// `geometry_msgs/msg/TwistStamped`.
    pub struct TwistStamped ("geometry_msgs/msg/TwistStamped",
        include_str!("../interfaces/geometry_msgs/msg/TwistStamped.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub twist: Twist = "geometry_msgs/Twist",
    }
}

ros_message! {
    /// `geometry_msgs/msg/Wrench`: (force; torque).
    pub struct Wrench ("geometry_msgs/msg/Wrench",
        include_str!("../interfaces/geometry_msgs/msg/Wrench.msg"), derive_default) {
        pub force: Vector3 = "geometry_msgs/Vector3",
        pub torque: Vector3 = "geometry_msgs/Vector3",
    }
}

ros_message! {
    /// `geometry_msgs/msg/WrenchStamped`.
    pub struct WrenchStamped ("geometry_msgs/msg/WrenchStamped",
        include_str!("../interfaces/geometry_msgs/msg/WrenchStamped.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub wrench: Wrench = "geometry_msgs/Wrench",
    }
}

ros_message! {
    /// `geometry_msgs/msg/Transform`.
    pub struct Transform ("geometry_msgs/msg/Transform",
        include_str!("../interfaces/geometry_msgs/msg/Transform.msg"), derive_default) {
        pub translation: Vector3 = "geometry_msgs/Vector3",
        pub rotation: Quaternion = "geometry_msgs/Quaternion",
    }
}

ros_message! {
    /// `geometry_msgs/msg/TransformStamped`: `header.frame_id` is the parent frame.
    pub struct TransformStamped ("geometry_msgs/msg/TransformStamped",
        include_str!("../interfaces/geometry_msgs/msg/TransformStamped.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub child_frame_id: String = "string",
        pub transform: Transform = "geometry_msgs/Transform",
    }
}

ros_message! {
    /// `geometry_msgs/msg/PoseWithCovariance` (row-major 6x6, (x, y, z, rot x, rot y, rot z)).
    pub struct PoseWithCovariance ("geometry_msgs/msg/PoseWithCovariance",
        include_str!("../interfaces/geometry_msgs/msg/PoseWithCovariance.msg"), custom_default) {
        pub pose: Pose = "geometry_msgs/Pose",
        #[serde(with = "crate::big_array")]
        pub covariance: [f64; 36] = "float64[36]",
    }
}

impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

ros_message! {
    /// `geometry_msgs/msg/TwistWithCovariance`.
    pub struct TwistWithCovariance ("geometry_msgs/msg/TwistWithCovariance",
        include_str!("../interfaces/geometry_msgs/msg/TwistWithCovariance.msg"), custom_default) {
        pub twist: Twist = "geometry_msgs/Twist",
        #[serde(with = "crate::big_array")]
        pub covariance: [f64; 36] = "float64[36]",
    }
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}

ros_message! {
    /// `geometry_msgs/msg/Accel`: (linear; angular) acceleration.
    pub struct Accel ("geometry_msgs/msg/Accel",
        include_str!("../interfaces/geometry_msgs/msg/Accel.msg"), derive_default) {
        pub linear: Vector3 = "geometry_msgs/Vector3",
        pub angular: Vector3 = "geometry_msgs/Vector3",
    }
}

ros_message! {
    /// `geometry_msgs/msg/AccelStamped`.
    pub struct AccelStamped ("geometry_msgs/msg/AccelStamped",
        include_str!("../interfaces/geometry_msgs/msg/AccelStamped.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub accel: Accel = "geometry_msgs/Accel",
    }
}

//! `visualization_msgs`: Marker and MarkerArray, what RViz, Foxglove and Lichtblick draw without
//! plug-ins (`/team/markers`).

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::macros::ros_message;
use crate::sensor_msgs::CompressedImage;
use crate::std_msgs::{ColorRGBA, Header};

ros_message! {
    /// `visualization_msgs/msg/UVCoordinate`: a vertex's place in a texture, each in [0, 1].
    pub struct UVCoordinate ("visualization_msgs/msg/UVCoordinate",
        include_str!("../interfaces/visualization_msgs/msg/UVCoordinate.msg"), derive_default) {
        pub u: f32 = "float32",
        pub v: f32 = "float32",
    }
}

ros_message! {
    /// `visualization_msgs/msg/MeshFile`: a mesh file sent in the message.
    pub struct MeshFile ("visualization_msgs/msg/MeshFile",
        include_str!("../interfaces/visualization_msgs/msg/MeshFile.msg"), derive_default) {
        pub filename: String = "string",
        pub data: Vec<u8> = "uint8[]",
    }
}

ros_message! {
    /// `visualization_msgs/msg/Marker`: one shape (`type`, the associated constants) in
    /// `header.frame_id`, named by (`ns`, `id`). `Default` has the identity orientation
    /// (`geometry_msgs/Quaternion`'s `w 1`).
    pub struct Marker ("visualization_msgs/msg/Marker",
        include_str!("../interfaces/visualization_msgs/msg/Marker.msg"), derive_default) {
        pub header: Header = "std_msgs/Header",
        pub ns: String = "string",
        pub id: i32 = "int32",
        pub r#type: i32 = "int32",
        pub action: i32 = "int32",
        pub pose: Pose = "geometry_msgs/Pose",
        pub scale: Vector3 = "geometry_msgs/Vector3",
        pub color: ColorRGBA = "std_msgs/ColorRGBA",
        pub lifetime: Duration = "builtin_interfaces/Duration",
        pub frame_locked: bool = "bool",
        pub points: Vec<Point> = "geometry_msgs/Point[]",
        pub colors: Vec<ColorRGBA> = "std_msgs/ColorRGBA[]",
        pub texture_resource: String = "string",
        pub texture: CompressedImage = "sensor_msgs/CompressedImage",
        pub uv_coordinates: Vec<UVCoordinate> = "visualization_msgs/UVCoordinate[]",
        pub text: String = "string",
        pub mesh_resource: String = "string",
        pub mesh_file: MeshFile = "visualization_msgs/MeshFile",
        pub mesh_use_embedded_materials: bool = "bool",
    }
}

impl Marker {
    pub const ARROW: i32 = 0;
    pub const CUBE: i32 = 1;
    pub const SPHERE: i32 = 2;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const LINE_LIST: i32 = 5;
    pub const CUBE_LIST: i32 = 6;
    pub const SPHERE_LIST: i32 = 7;
    pub const POINTS: i32 = 8;
    pub const TEXT_VIEW_FACING: i32 = 9;
    pub const MESH_RESOURCE: i32 = 10;
    pub const TRIANGLE_LIST: i32 = 11;
    pub const ARROW_STRIP: i32 = 12;
    pub const ADD: i32 = 0;
    pub const MODIFY: i32 = 0;
    pub const DELETE: i32 = 2;
    pub const DELETEALL: i32 = 3;
    /// `(name, value)` of the `.msg` constants, checked against the `.msg` text by the tests.
    pub const CONSTANTS: &'static [(&'static str, i64)] = &[
        ("ARROW", 0),
        ("CUBE", 1),
        ("SPHERE", 2),
        ("CYLINDER", 3),
        ("LINE_STRIP", 4),
        ("LINE_LIST", 5),
        ("CUBE_LIST", 6),
        ("SPHERE_LIST", 7),
        ("POINTS", 8),
        ("TEXT_VIEW_FACING", 9),
        ("MESH_RESOURCE", 10),
        ("TRIANGLE_LIST", 11),
        ("ARROW_STRIP", 12),
        ("ADD", 0),
        ("MODIFY", 0),
        ("DELETE", 2),
        ("DELETEALL", 3),
    ];
}

ros_message! {
    /// `visualization_msgs/msg/MarkerArray`: several markers at once (each replaces the one of its
    /// `ns` and `id`).
    pub struct MarkerArray ("visualization_msgs/msg/MarkerArray",
        include_str!("../interfaces/visualization_msgs/msg/MarkerArray.msg"), derive_default) {
        pub markers: Vec<Marker> = "visualization_msgs/Marker[]",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_marker_has_the_identity_orientation_and_adds() {
        let m = Marker::default();
        assert_eq!(m.pose.orientation.w, 1.0);
        assert_eq!(
            (
                m.pose.orientation.x,
                m.pose.orientation.y,
                m.pose.orientation.z
            ),
            (0.0, 0.0, 0.0)
        );
        assert_eq!(m.action, Marker::ADD);
        assert_eq!(m.lifetime.to_nanos(), 0, "0: forever");
    }
}

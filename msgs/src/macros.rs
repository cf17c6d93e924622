//! `ros_message!`: a struct with serde derives plus its [`crate::RosMessage`] impl.
//!
//! Each field is written `name: RustType = "ros type"`; the ros type is the canonical `.msg`
//! spelling (`float64[36]`, `geometry_msgs/Pose`) and is checked by the tests against the
//! official `.msg` files, so a Rust field that drifts from ROS fails loudly.
//! `derive_default` derives `Default`; `custom_default` leaves it to a hand-written impl
//! (for ROS default values such as `Quaternion.w = 1`, or arrays longer than 32).

macro_rules! ros_message {
    (
        $(#[$m:meta])*
        pub struct $name:ident ($type_name:literal, $text:expr, $default:ident) {
            $( $(#[$fm:meta])* pub $field:ident : $fty:ty = $ros:literal ),* $(,)?
        }
    ) => {
        ros_message!(@struct $default; $(#[$m])* $name { $( $(#[$fm])* $field : $fty ),* });
        impl $crate::RosMessage for $name {
            const TYPE_NAME: &'static str = $type_name;
            const MSG_TEXT: &'static str = $text;
            fn fields() -> &'static [(&'static str, &'static str)] {
                &[ $( (stringify!($field), $ros) ),* ]
            }
        }
    };
    (@struct derive_default; $(#[$m:meta])* $name:ident { $( $(#[$fm:meta])* $field:ident : $fty:ty ),* }) => {
        $(#[$m])*
        #[derive(Clone, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
        pub struct $name { $( $(#[$fm])* pub $field: $fty, )* }
    };
    (@struct custom_default; $(#[$m:meta])* $name:ident { $( $(#[$fm:meta])* $field:ident : $fty:ty ),* }) => {
        $(#[$m])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct $name { $( $(#[$fm])* pub $field: $fty, )* }
    };
}

pub(crate) use ros_message;

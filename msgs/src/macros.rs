//! `ros_message!`: a struct with serde derives plus its [`crate::RosMessage`] impl.
//!
//! Each field is written `name: RustType = "ros type"`; the ros type is the canonical `.msg`
//! spelling (`float64[36]`, `geometry_msgs/Pose`) and is checked by the tests against the
//! official `.msg` files, so a Rust field that drifts from ROS fails loudly.
//! `derive_default` derives `Default`; `custom_default` leaves it to a hand-written impl
//! (for ROS default values such as `Quaternion.w = 1`, or arrays longer than 32).
//! `Clone` is written out with a field-wise `clone_from` (capacity of strings and vectors
//! reused: copying into a recycled message allocates nothing once it has the sizes).
//! A field named by a Rust keyword is written as a raw identifier (`pub r#type: i32 = "int32"`,
//! visualization_msgs/Marker's `type`): serde and [`crate::RosMessage::fields`] call it `type`.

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
                const FIELDS: &[(&str, &str)] =
                    &[ $( ($crate::macros::ros_field_name(stringify!($field)), $ros) ),* ];
                FIELDS
            }
        }
    };
    (@struct derive_default; $(#[$m:meta])* $name:ident { $( $(#[$fm:meta])* $field:ident : $fty:ty ),* }) => {
        $(#[$m])*
        #[derive(Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
        pub struct $name { $( $(#[$fm])* pub $field: $fty, )* }
        ros_message!(@clone $name { $( $field ),* });
    };
    (@struct custom_default; $(#[$m:meta])* $name:ident { $( $(#[$fm:meta])* $field:ident : $fty:ty ),* }) => {
        $(#[$m])*
        #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct $name { $( $(#[$fm])* pub $field: $fty, )* }
        ros_message!(@clone $name { $( $field ),* });
    };
    // Clone with a field-wise `clone_from` (derive(Clone) replaces the whole value, allocating
    // every String and Vec anew): copying into a reused message (coop_runtime's loaned
    // messages) keeps the capacity of its strings and vectors, so a steady stream allocates
    // nothing.
    (@clone $name:ident { $( $field:ident ),* }) => {
        impl Clone for $name {
            fn clone(&self) -> Self {
                $name { $( $field: Clone::clone(&self.$field), )* }
            }
            fn clone_from(&mut self, source: &Self) {
                let _ = source;
                $( Clone::clone_from(&mut self.$field, &source.$field); )*
            }
        }
    };
}

pub(crate) use ros_message;

/// A field's ROS name: its Rust identifier without the `r#` of a raw identifier (`r#type` -> `type`).
pub(crate) const fn ros_field_name(rust: &'static str) -> &'static str {
    let b = rust.as_bytes();
    if b.len() > 2 && b[0] == b'r' && b[1] == b'#' {
        let (_, rest) = b.split_at(2);
        match std::str::from_utf8(rest) {
            Ok(s) => s,
            Err(_) => rust,
        }
    } else {
        rust
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn raw_identifiers_lose_their_prefix() {
        assert_eq!(super::ros_field_name("r#type"), "type");
        assert_eq!(super::ros_field_name("rho"), "rho");
        assert_eq!(super::ros_field_name("r"), "r");
    }
}

//! ROS 2 parameters: typed declarations with descriptors, ROS 2 YAML files, command-line
//! overrides with rcl's precedence, validation, and a lock-free read path for node loops.

pub mod decl;
pub mod store;
pub mod yaml;

pub use decl::{NumericRange, Param, ParamDescriptor, ParamRead, ParamView, Validator};
pub use ros2_client::parameters::ParameterType as ParamType;
/// Parameter value (re-exported from ros2-client: NotSet, Boolean, Integer, Double, String,
/// ByteArray, BooleanArray, IntegerArray, DoubleArray, StringArray).
pub use ros2_client::ParameterValue as ParamValue;
pub use store::{CellValue, DeclaredValue, ParamCell, ParamChange, ParamStore, ParamWatcher};

/// Type name as rclcpp prints it (`rclcpp::to_string(ParameterType)`).
pub fn type_name(t: ParamType) -> &'static str {
    match t {
        ParamType::NotSet => "not set",
        ParamType::Bool => "bool",
        ParamType::Integer => "integer",
        ParamType::Double => "double",
        ParamType::String => "string",
        ParamType::ByteArray => "byte_array",
        ParamType::BoolArray => "bool_array",
        ParamType::IntegerArray => "integer_array",
        ParamType::DoubleArray => "double_array",
        ParamType::StringArray => "string_array",
    }
}

/// Type of a value.
pub fn type_of(v: &ParamValue) -> ParamType {
    v.to_parameter_type()
}

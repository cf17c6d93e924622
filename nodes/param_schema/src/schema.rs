//! A node's parameter schema: the YAML file that writes each parameter's name, type, default, bounds,
//! read-only flag and description once (the format of ros2_controllers' generate_parameter_library).
//!
//! ```yaml
//! arm:                       # the node; nested maps are groups, joined with '.'
//!   ts:
//!     type: double           # bool, int, double, string, bool_array, int_array, double_array, string_array
//!     default_value: 0.001
//!     read_only: true        # optional, false
//!     description: "Sample time Ts [s]"
//!     additional_constraints: "..."   # optional, free text for describe_parameters
//!     validation:            # optional
//!       bounds<>: [1.0e-5, 0.1]       # numbers: inclusive range
//!       one_of<>: [[lockstep, realtime]]   # strings: the accepted values
//! ```

use std::path::{Path, PathBuf};

use serde_yaml::{Mapping, Value};

/// Why a schema file was refused: the file and the reason (naming the parameter).
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", file.display())]
pub struct SchemaError {
    pub file: PathBuf,
    pub reason: String,
}

/// A parameter's type, by the schema's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    Bool,
    Int,
    Double,
    String,
    BoolArray,
    IntArray,
    DoubleArray,
    StringArray,
}

impl ParamKind {
    /// From the schema's `type:`.
    pub fn parse(s: &str) -> Option<ParamKind> {
        Some(match s {
            "bool" => ParamKind::Bool,
            "int" => ParamKind::Int,
            "double" => ParamKind::Double,
            "string" => ParamKind::String,
            "bool_array" => ParamKind::BoolArray,
            "int_array" => ParamKind::IntArray,
            "double_array" => ParamKind::DoubleArray,
            "string_array" => ParamKind::StringArray,
            _ => return None,
        })
    }
    /// The schema's name of the type.
    pub fn name(self) -> &'static str {
        match self {
            ParamKind::Bool => "bool",
            ParamKind::Int => "int",
            ParamKind::Double => "double",
            ParamKind::String => "string",
            ParamKind::BoolArray => "bool_array",
            ParamKind::IntArray => "int_array",
            ParamKind::DoubleArray => "double_array",
            ParamKind::StringArray => "string_array",
        }
    }
    fn is_numeric(self) -> bool {
        matches!(self, ParamKind::Int | ParamKind::Double)
    }
}

/// A parameter's default, typed.
#[derive(Debug, Clone, PartialEq)]
pub enum DefaultValue {
    Bool(bool),
    Int(i64),
    Double(f64),
    String(String),
    BoolArray(Vec<bool>),
    IntArray(Vec<i64>),
    DoubleArray(Vec<f64>),
    StringArray(Vec<String>),
}

impl DefaultValue {
    /// The value's type.
    pub fn kind(&self) -> ParamKind {
        match self {
            DefaultValue::Bool(_) => ParamKind::Bool,
            DefaultValue::Int(_) => ParamKind::Int,
            DefaultValue::Double(_) => ParamKind::Double,
            DefaultValue::String(_) => ParamKind::String,
            DefaultValue::BoolArray(_) => ParamKind::BoolArray,
            DefaultValue::IntArray(_) => ParamKind::IntArray,
            DefaultValue::DoubleArray(_) => ParamKind::DoubleArray,
            DefaultValue::StringArray(_) => ParamKind::StringArray,
        }
    }
}

/// One parameter of a schema.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Full name, groups joined with '.' (`impedance.stiffness`).
    pub name: String,
    pub kind: ParamKind,
    pub default: DefaultValue,
    pub description: String,
    pub additional_constraints: String,
    pub read_only: bool,
    /// `bounds<>`: inclusive range of a number.
    pub bounds: Option<(f64, f64)>,
    /// `one_of<>`: the accepted values of a string.
    pub one_of: Vec<String>,
}

/// A node's schema: its name (the file's top key) and its parameters in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    pub node: String,
    pub params: Vec<ParamSpec>,
}

impl Schema {
    /// Reads a schema file.
    pub fn load(path: &Path) -> Result<Schema, SchemaError> {
        let text = std::fs::read_to_string(path).map_err(|e| SchemaError {
            file: path.to_path_buf(),
            reason: format!("cannot read: {e}"),
        })?;
        Schema::parse(path, &text)
    }

    /// Parses a schema's text (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> Result<Schema, SchemaError> {
        let err = |reason: String| SchemaError {
            file: path.to_path_buf(),
            reason,
        };
        let root: Value = serde_yaml::from_str(text).map_err(|e| err(e.to_string()))?;
        let Some(top) = root.as_mapping() else {
            return Err(err(
                "the top level must be a map `node: {parameters}`".into()
            ));
        };
        if top.len() != 1 {
            return Err(err(format!(
                "the top level must hold exactly one key (the node), found {}",
                top.len()
            )));
        }
        let (node, body) = top.iter().next().expect("one key");
        let node = node
            .as_str()
            .ok_or_else(|| err("the node key must be a string".into()))?
            .to_string();
        let body = body
            .as_mapping()
            .ok_or_else(|| err(format!("'{node}' must be a map of parameters")))?;
        let mut params = vec![];
        collect(body, "", &mut params).map_err(err)?;
        if params.is_empty() {
            return Err(err(format!("'{node}' declares no parameter")));
        }
        Ok(Schema { node, params })
    }

    /// The parameter of this name.
    pub fn get(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

fn is_leaf(m: &Mapping) -> bool {
    m.get("type").is_some_and(Value::is_string)
}

fn collect(m: &Mapping, prefix: &str, out: &mut Vec<ParamSpec>) -> Result<(), String> {
    for (k, v) in m {
        let k = k
            .as_str()
            .ok_or_else(|| format!("key {k:?} under '{prefix}' is not a string"))?;
        if k.is_empty() || !k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!(
                "name '{prefix}{k}': a part of a name is letters, digits and '_'"
            ));
        }
        let name = format!("{prefix}{k}");
        let m = v
            .as_mapping()
            .ok_or_else(|| format!("'{name}' is neither a group nor a parameter (no `type:`)"))?;
        if is_leaf(m) {
            out.push(leaf(&name, m)?);
        } else {
            collect(m, &format!("{name}."), out)?;
        }
    }
    Ok(())
}

fn leaf(name: &str, m: &Mapping) -> Result<ParamSpec, String> {
    for k in m.keys() {
        let k = k.as_str().unwrap_or("");
        if ![
            "type",
            "default_value",
            "description",
            "read_only",
            "additional_constraints",
            "validation",
        ]
        .contains(&k)
        {
            return Err(format!("'{name}': unknown key '{k}'"));
        }
    }
    let ty = m.get("type").and_then(Value::as_str).unwrap_or("");
    let kind = ParamKind::parse(ty).ok_or_else(|| {
        format!("'{name}': unknown type '{ty}' (bool, int, double, string, bool_array, int_array, double_array, string_array)")
    })?;
    let dv = m
        .get("default_value")
        .ok_or_else(|| format!("'{name}': no default_value (every parameter has one default)"))?;
    let default = default_of(name, kind, dv)?;
    let text = |key: &str| -> Result<String, String> {
        match m.get(key) {
            None => Ok(String::new()),
            Some(Value::String(s)) => Ok(s.trim().to_string()),
            Some(v) => Err(format!("'{name}': {key} must be a string, got {v:?}")),
        }
    };
    let description = text("description")?;
    if description.is_empty() {
        return Err(format!("'{name}': no description"));
    }
    let read_only = match m.get("read_only") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            return Err(format!(
                "'{name}': read_only must be true or false, got {v:?}"
            ))
        }
    };
    let mut spec = ParamSpec {
        name: name.to_string(),
        kind,
        default,
        description,
        additional_constraints: text("additional_constraints")?,
        read_only,
        bounds: None,
        one_of: vec![],
    };
    if let Some(v) = m.get("validation") {
        let v = v
            .as_mapping()
            .ok_or_else(|| format!("'{name}': validation must be a map"))?;
        for (rule, args) in v {
            let rule = rule.as_str().unwrap_or("");
            match rule {
                "bounds<>" => spec.bounds = Some(bounds(name, kind, args)?),
                "one_of<>" => spec.one_of = one_of(name, kind, args)?,
                _ => {
                    return Err(format!(
                        "'{name}': unknown validation '{rule}' (bounds<>, one_of<>)"
                    ))
                }
            }
        }
    }
    check_default(&spec)?;
    Ok(spec)
}

fn number(v: &Value) -> Option<f64> {
    v.as_f64().or_else(|| v.as_i64().map(|i| i as f64))
}

fn bounds(name: &str, kind: ParamKind, args: &Value) -> Result<(f64, f64), String> {
    if !kind.is_numeric() {
        return Err(format!(
            "'{name}': bounds<> needs an int or double parameter"
        ));
    }
    let a = args
        .as_sequence()
        .map(|s| s.iter().map(number).collect::<Vec<_>>());
    match a.as_deref() {
        Some([Some(lo), Some(hi)]) if lo <= hi => {
            if kind == ParamKind::Int && (lo.fract() != 0.0 || hi.fract() != 0.0) {
                return Err(format!("'{name}': bounds<> of an int must be integers"));
            }
            Ok((*lo, *hi))
        }
        _ => Err(format!(
            "'{name}': bounds<> must be [low, high] with low <= high"
        )),
    }
}

fn one_of(name: &str, kind: ParamKind, args: &Value) -> Result<Vec<String>, String> {
    if kind != ParamKind::String {
        return Err(format!("'{name}': one_of<> needs a string parameter"));
    }
    let values = args
        .as_sequence()
        .and_then(|s| s.first())
        .and_then(Value::as_sequence)
        .map(|s| {
            s.iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
        });
    match values {
        Some(Some(v)) if !v.is_empty() => Ok(v),
        _ => Err(format!("'{name}': one_of<> must be [[value, ...]]")),
    }
}

fn default_of(name: &str, kind: ParamKind, v: &Value) -> Result<DefaultValue, String> {
    let bad = || format!("'{name}': default_value {v:?} is not a {}", kind.name());
    let seq = || v.as_sequence().ok_or_else(bad);
    Ok(match kind {
        ParamKind::Bool => DefaultValue::Bool(v.as_bool().ok_or_else(bad)?),
        ParamKind::Int => DefaultValue::Int(v.as_i64().ok_or_else(bad)?),
        ParamKind::Double => DefaultValue::Double(number(v).ok_or_else(bad)?),
        ParamKind::String => DefaultValue::String(v.as_str().ok_or_else(bad)?.to_string()),
        ParamKind::BoolArray => DefaultValue::BoolArray(
            seq()?
                .iter()
                .map(Value::as_bool)
                .collect::<Option<_>>()
                .ok_or_else(bad)?,
        ),
        ParamKind::IntArray => DefaultValue::IntArray(
            seq()?
                .iter()
                .map(Value::as_i64)
                .collect::<Option<_>>()
                .ok_or_else(bad)?,
        ),
        ParamKind::DoubleArray => DefaultValue::DoubleArray(
            seq()?
                .iter()
                .map(number)
                .collect::<Option<_>>()
                .ok_or_else(bad)?,
        ),
        ParamKind::StringArray => DefaultValue::StringArray(
            seq()?
                .iter()
                .map(|s| s.as_str().map(str::to_string))
                .collect::<Option<_>>()
                .ok_or_else(bad)?,
        ),
    })
}

/// The default must satisfy the parameter's own validation.
fn check_default(p: &ParamSpec) -> Result<(), String> {
    if let Some((lo, hi)) = p.bounds {
        let x = match p.default {
            DefaultValue::Int(i) => i as f64,
            DefaultValue::Double(x) => x,
            _ => unreachable!("bounds<> checked numeric"),
        };
        if !(lo..=hi).contains(&x) {
            return Err(format!(
                "'{}': default_value {x} is outside bounds<> [{lo}, {hi}]",
                p.name
            ));
        }
    }
    if let (false, DefaultValue::String(s)) = (p.one_of.is_empty(), &p.default) {
        if !p.one_of.contains(s) {
            return Err(format!(
                "'{}': default_value '{s}' is not one_of<> {:?}",
                p.name, p.one_of
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str) -> Result<Schema, SchemaError> {
        Schema::parse(Path::new("test.yaml"), t)
    }

    #[test]
    fn groups_are_joined_with_dots_in_file_order() {
        let s = parse(
            "arm:\n  ts: {type: double, default_value: 0.001, read_only: true, description: Ts, validation: {bounds<>: [1.0e-5, 0.1]}}\n  impedance:\n    mass: {type: double_array, default_value: [6.0, 6], description: M}\n  mode: {type: string, default_value: lockstep, description: m, validation: {one_of<>: [[lockstep, realtime]]}}\n",
        )
        .unwrap();
        assert_eq!(s.node, "arm");
        let names: Vec<_> = s.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["ts", "impedance.mass", "mode"]);
        assert_eq!(s.params[0].bounds, Some((1e-5, 0.1)));
        assert!(s.params[0].read_only);
        assert_eq!(
            s.params[1].default,
            DefaultValue::DoubleArray(vec![6.0, 6.0])
        );
        assert_eq!(s.params[2].one_of, ["lockstep", "realtime"]);
    }

    #[test]
    fn refusals_name_the_file_the_parameter_and_the_reason() {
        for (text, reason) in [
            ("a:\n  x: {type: float, default_value: 1, description: d}\n", "'x': unknown type 'float'"),
            ("a:\n  x: {type: double, description: d}\n", "'x': no default_value"),
            ("a:\n  x: {type: double, default_value: 1}\n", "'x': no description"),
            ("a:\n  x: {type: int, default_value: 0.5, description: d}\n", "default_value"),
            ("a:\n  x: {type: double, default_value: 2, description: d, validation: {bounds<>: [0, 1]}}\n", "outside bounds<>"),
            ("a:\n  x: {type: string, default_value: z, description: d, validation: {one_of<>: [[a, b]]}}\n", "not one_of<>"),
            ("a:\n  x: {type: double, default_value: 1, description: d, valid: 1}\n", "unknown key 'valid'"),
            ("a:\n  g:\n    x: 3\n", "'g.x' is neither a group nor a parameter"),
            ("a: 1\nb: 2\n", "exactly one key"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.starts_with("test.yaml: "), "{e}");
            assert!(e.contains(reason), "{text}: {e}");
        }
    }
}

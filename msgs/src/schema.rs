//! The ROS 2 `.msg` interface language and the `ros2msg` schema encoding.
//!
//! * [`parse_msg`] parses one `.msg` text (fields, defaults, constants, comments).
//! * [`parse_definition`] parses a complete `ros2msg` definition (what MCAP stores as a schema):
//!   the root text, then for each dependency a line of 80 `=`, a line `MSG: pkg/Type` and its text.
//! * [`full_definition`] builds that text exactly as rosbag2's `LocalMessageDefinitionSource` does.
//! * [`type_hash`] computes the RIHS01 type hash (REP 2011) as `rosidl_generator_type_description`.

use std::collections::{BTreeMap, BTreeSet};

use crate::errors::SchemaError;
use crate::sha256::sha256_hex;

/// The delimiter line between definitions in a `ros2msg` schema: exactly 80 `=`.
pub const DELIMITER: &str =
    "================================================================================";

/// A primitive (non-string) type of the `.msg` language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primitive {
    Bool,
    Byte,
    Char,
    Float32,
    Float64,
    Int8,
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Int64,
    Uint64,
}

impl Primitive {
    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "bool" => Self::Bool,
            "byte" => Self::Byte,
            "char" => Self::Char,
            "float32" => Self::Float32,
            "float64" => Self::Float64,
            "int8" => Self::Int8,
            "uint8" => Self::Uint8,
            "int16" => Self::Int16,
            "uint16" => Self::Uint16,
            "int32" => Self::Int32,
            "uint32" => Self::Uint32,
            "int64" => Self::Int64,
            "uint64" => Self::Uint64,
            _ => return None,
        })
    }

    /// The `.msg` spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bool => "bool",
            Self::Byte => "byte",
            Self::Char => "char",
            Self::Float32 => "float32",
            Self::Float64 => "float64",
            Self::Int8 => "int8",
            Self::Uint8 => "uint8",
            Self::Int16 => "int16",
            Self::Uint16 => "uint16",
            Self::Int32 => "int32",
            Self::Uint32 => "uint32",
            Self::Int64 => "int64",
            Self::Uint64 => "uint64",
        }
    }

    /// `type_description_interfaces/msg/FieldType` id (the IDL type the `.msg` type maps to).
    fn type_id(self) -> u8 {
        match self {
            Self::Int8 => 2,
            Self::Uint8 | Self::Char => 3, // rosidl maps msg `char` to IDL uint8
            Self::Int16 => 4,
            Self::Uint16 => 5,
            Self::Int32 => 6,
            Self::Uint32 => 7,
            Self::Int64 => 8,
            Self::Uint64 => 9,
            Self::Float32 => 10,
            Self::Float64 => 11,
            Self::Bool => 15,
            Self::Byte => 16, // msg `byte` is IDL octet
        }
    }
}

/// The element type of a field.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BaseType {
    Primitive(Primitive),
    /// `string` or `string<=N`.
    String {
        bound: Option<u32>,
    },
    /// `wstring` or `wstring<=N`.
    WString {
        bound: Option<u32>,
    },
    /// A message type, always resolved to its package (`std_msgs/Header`).
    Nested {
        package: String,
        name: String,
    },
}

/// Scalar or which kind of array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArrayKind {
    Single,
    /// `T[N]`
    Fixed(u32),
    /// `T[<=N]`
    Bounded(u32),
    /// `T[]`
    Unbounded,
}

/// The full type of a field.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldType {
    pub base: BaseType,
    pub array: ArrayKind,
}

impl FieldType {
    /// Canonical `.msg` spelling with the package always written: `float64[36]`,
    /// `geometry_msgs/Pose`, `string<=8[]`.
    pub fn canonical(&self) -> String {
        let mut s = match &self.base {
            BaseType::Primitive(p) => p.name().to_string(),
            BaseType::String { bound: None } => "string".into(),
            BaseType::String { bound: Some(n) } => format!("string<={n}"),
            BaseType::WString { bound: None } => "wstring".into(),
            BaseType::WString { bound: Some(n) } => format!("wstring<={n}"),
            BaseType::Nested { package, name } => format!("{package}/{name}"),
        };
        match self.array {
            ArrayKind::Single => {}
            ArrayKind::Fixed(n) => s.push_str(&format!("[{n}]")),
            ArrayKind::Bounded(n) => s.push_str(&format!("[<={n}]")),
            ArrayKind::Unbounded => s.push_str("[]"),
        }
        s
    }

    /// `pkg/Type` of the nested message type, if any.
    pub fn nested(&self) -> Option<String> {
        match &self.base {
            BaseType::Nested { package, name } => Some(format!("{package}/{name}")),
            _ => None,
        }
    }
}

/// A field declaration `type name [default]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub ty: FieldType,
    /// Default value text as written, if any.
    pub default: Option<String>,
}

/// A constant declaration `type NAME=value`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Constant {
    pub name: String,
    pub ty: FieldType,
    pub value: String,
}

/// One parsed `.msg` text.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct MsgSpec {
    pub package: String,
    pub name: String,
    pub fields: Vec<Field>,
    pub constants: Vec<Constant>,
}

impl MsgSpec {
    /// `(name, canonical type)` per field, in declaration order.
    pub fn field_signature(&self) -> Vec<(String, String)> {
        self.fields
            .iter()
            .map(|f| (f.name.clone(), f.ty.canonical()))
            .collect()
    }

    /// Nested types this one uses directly (`pkg/Type`), sorted and unique like rosbag2's
    /// `std::set`.
    pub fn dependencies(&self) -> BTreeSet<String> {
        self.fields.iter().filter_map(|f| f.ty.nested()).collect()
    }
}

/// Splits `pkg/Type` or `pkg/msg/Type` into `(pkg, Type)`.
pub fn split_type_name(full: &str) -> Result<(&str, &str), SchemaError> {
    let parts: Vec<&str> = full.split('/').collect();
    match parts.as_slice() {
        [p, n] if !p.is_empty() && !n.is_empty() => Ok((p, n)),
        [p, "msg", n] if !p.is_empty() && !n.is_empty() => Ok((p, n)),
        _ => Err(SchemaError::BadTypeName(full.to_string())),
    }
}

fn is_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic())
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

fn parse_bound(s: &str, line: usize, what: &str) -> Result<u32, SchemaError> {
    s.trim().parse::<u32>().map_err(|_| SchemaError::Syntax {
        line,
        reason: format!("bad {what} bound `{s}`"),
    })
}

fn parse_type(tok: &str, package: &str, line: usize) -> Result<FieldType, SchemaError> {
    let (base_str, array) = match tok.find('[') {
        None => (tok, ArrayKind::Single),
        Some(i) => {
            let rest = &tok[i + 1..];
            let inner = rest.strip_suffix(']').ok_or_else(|| SchemaError::Syntax {
                line,
                reason: format!("unterminated array in `{tok}`"),
            })?;
            let array = if inner.is_empty() {
                ArrayKind::Unbounded
            } else if let Some(n) = inner.strip_prefix("<=") {
                ArrayKind::Bounded(parse_bound(n, line, "array")?)
            } else {
                ArrayKind::Fixed(parse_bound(inner, line, "array")?)
            };
            (&tok[..i], array)
        }
    };
    let base = if let Some(p) = Primitive::from_name(base_str) {
        BaseType::Primitive(p)
    } else if base_str == "string" {
        BaseType::String { bound: None }
    } else if let Some(n) = base_str.strip_prefix("string<=") {
        BaseType::String {
            bound: Some(parse_bound(n, line, "string")?),
        }
    } else if base_str == "wstring" {
        BaseType::WString { bound: None }
    } else if let Some(n) = base_str.strip_prefix("wstring<=") {
        BaseType::WString {
            bound: Some(parse_bound(n, line, "wstring")?),
        }
    } else {
        let (pkg, name) = match base_str.split('/').collect::<Vec<_>>().as_slice() {
            [n] => (package.to_string(), n.to_string()),
            [p, n] => (p.to_string(), n.to_string()),
            [p, "msg", n] => (p.to_string(), n.to_string()),
            _ => {
                return Err(SchemaError::Syntax {
                    line,
                    reason: format!("bad type `{base_str}`"),
                })
            }
        };
        if !is_ident(&pkg) || !is_ident(&name) {
            return Err(SchemaError::Syntax {
                line,
                reason: format!("bad type `{base_str}`"),
            });
        }
        BaseType::Nested { package: pkg, name }
    };
    Ok(FieldType { base, array })
}

fn strip_comment(s: &str) -> &str {
    match s.find('#') {
        Some(i) => &s[..i],
        None => s,
    }
}

/// Parses one `.msg` text of type `package/name`. Line numbers in errors are 1-based.
pub fn parse_msg(package: &str, name: &str, text: &str) -> Result<MsgSpec, SchemaError> {
    let mut spec = MsgSpec {
        package: package.to_string(),
        name: name.to_string(),
        ..Default::default()
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let (ty_tok, rest) = match trimmed.find(char::is_whitespace) {
            Some(k) => (&trimmed[..k], trimmed[k..].trim_start()),
            None => {
                return Err(SchemaError::Syntax {
                    line,
                    reason: format!("missing field name after `{trimmed}`"),
                })
            }
        };
        let ty = parse_type(ty_tok, package, line)?;
        // constant: NAME=value (string constants keep '#' in their value)
        if let Some(eq) = rest.find('=') {
            let cname = rest[..eq].trim();
            if is_ident(cname) {
                let value_raw = &rest[eq + 1..];
                let value = if matches!(ty.base, BaseType::String { .. } | BaseType::WString { .. })
                {
                    value_raw.trim().to_string()
                } else {
                    strip_comment(value_raw).trim().to_string()
                };
                spec.constants.push(Constant {
                    name: cname.to_string(),
                    ty,
                    value,
                });
                continue;
            }
        }
        let rest = strip_comment(rest).trim();
        let (fname, default) = match rest.find(char::is_whitespace) {
            Some(k) => (&rest[..k], Some(rest[k..].trim().to_string())),
            None => (rest, None),
        };
        if !is_ident(fname) {
            return Err(SchemaError::Syntax {
                line,
                reason: format!("bad field name `{fname}`"),
            });
        }
        spec.fields.push(Field {
            name: fname.to_string(),
            ty,
            default: default.filter(|d| !d.is_empty()),
        });
    }
    Ok(spec)
}

/// Parses a complete `ros2msg` definition of `root_type` (`pkg/msg/Type` or `pkg/Type`) into
/// its types, root first, in text order, keyed by `pkg/Type`.
pub fn parse_definition(root_type: &str, text: &str) -> Result<Vec<MsgSpec>, SchemaError> {
    let (pkg, name) = split_type_name(root_type)?;
    let mut sections: Vec<(String, String, String)> = Vec::new();
    let mut cur = (pkg.to_string(), name.to_string(), String::new());
    let mut lines = text.split('\n').peekable();
    let mut line_no = 0usize;
    while let Some(l) = lines.next() {
        line_no += 1;
        if l.trim_end() == DELIMITER {
            let header = lines.next().ok_or(SchemaError::Syntax {
                line: line_no,
                reason: "delimiter without a `MSG:` line".into(),
            })?;
            line_no += 1;
            let tn = header
                .strip_prefix("MSG: ")
                .ok_or_else(|| SchemaError::Syntax {
                    line: line_no,
                    reason: format!("expected `MSG: pkg/Type`, found `{header}`"),
                })?
                .trim();
            let (p, n) = split_type_name(tn)?;
            sections.push(std::mem::replace(
                &mut cur,
                (p.to_string(), n.to_string(), String::new()),
            ));
        } else {
            cur.2.push_str(l);
            cur.2.push('\n');
        }
    }
    sections.push(cur);
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for (p, n, t) in sections {
        if !seen.insert(format!("{p}/{n}")) {
            return Err(SchemaError::Duplicate(format!("{p}/{n}")));
        }
        out.push(parse_msg(&p, &n, &t)?);
    }
    Ok(out)
}

/// Something that knows the `.msg` text of a type `pkg/Type`.
pub trait TextSource {
    fn msg_text(&self, pkg_type: &str) -> Option<&str>;
}

impl<F: Fn(&str) -> Option<&'static str>> TextSource for F {
    fn msg_text(&self, pkg_type: &str) -> Option<&str> {
        self(pkg_type)
    }
}

/// Builds the complete `ros2msg` definition of `root_type` exactly as rosbag2 (Jazzy)
/// `LocalMessageDefinitionSource::get_full_text` does: the root text verbatim, then depth first,
/// over each type's dependencies in sorted order, every type not yet emitted once as
/// `"\n" + 80 '=' + "\nMSG: pkg/Type\n" + text`.
pub fn full_definition(root_type: &str, src: &dyn TextSource) -> Result<String, SchemaError> {
    let (pkg, name) = split_type_name(root_type)?;
    let mut seen = BTreeSet::new();
    fn rec(
        pkg: &str,
        name: &str,
        src: &dyn TextSource,
        seen: &mut BTreeSet<String>,
        depth: u32,
    ) -> Result<String, SchemaError> {
        if depth == 0 {
            return Err(SchemaError::TooDeep(format!("{pkg}/{name}")));
        }
        let key = format!("{pkg}/{name}");
        let text = src
            .msg_text(&key)
            .ok_or_else(|| SchemaError::Unknown(key.clone()))?;
        let spec = parse_msg(pkg, name, text)?;
        let mut out = text.to_string();
        for dep in spec.dependencies() {
            if seen.insert(dep.clone()) {
                out.push('\n');
                out.push_str(DELIMITER);
                out.push_str("\nMSG: ");
                out.push_str(&dep);
                out.push('\n');
                let (p, n) = split_type_name(&dep)?;
                out.push_str(&rec(p, n, src, seen, depth - 1)?);
            }
        }
        Ok(out)
    }
    rec(pkg, name, src, &mut seen, 50)
}

fn field_type_json(ty: &FieldType) -> String {
    let (base_id, string_capacity, nested) = match &ty.base {
        BaseType::Primitive(p) => (p.type_id(), 0, String::new()),
        BaseType::String { bound: None } => (17, 0, String::new()),
        BaseType::WString { bound: None } => (18, 0, String::new()),
        BaseType::String { bound: Some(n) } => (21, *n, String::new()),
        BaseType::WString { bound: Some(n) } => (22, *n, String::new()),
        BaseType::Nested { package, name } => (1, 0, format!("{package}/msg/{name}")),
    };
    let (offset, capacity) = match ty.array {
        ArrayKind::Single => (0, 0),
        ArrayKind::Fixed(n) => (48, n),
        ArrayKind::Bounded(n) => (96, n),
        ArrayKind::Unbounded => (144, 0),
    };
    format!(
        "{{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": \"{}\"}}",
        base_id as u32 + offset,
        capacity,
        string_capacity,
        nested
    )
}

fn type_description_json(spec: &MsgSpec) -> String {
    let mut fields: Vec<String> = spec
        .fields
        .iter()
        .map(|f| {
            format!(
                "{{\"name\": \"{}\", \"type\": {}}}",
                f.name,
                field_type_json(&f.ty)
            )
        })
        .collect();
    if fields.is_empty() {
        // rosidl adds a dummy member to empty structures
        fields.push(format!(
            "{{\"name\": \"structure_needs_at_least_one_member\", \"type\": {}}}",
            field_type_json(&FieldType {
                base: BaseType::Primitive(Primitive::Uint8),
                array: ArrayKind::Single
            })
        ));
    }
    format!(
        "{{\"type_name\": \"{}/msg/{}\", \"fields\": [{}]}}",
        spec.package,
        spec.name,
        fields.join(", ")
    )
}

/// The exact JSON text REP 2011 hashes (Python `json.dumps(..., separators=(', ', ': '))` of the
/// TypeDescription without default values, referenced types sorted by name).
pub fn hashable_type_description(
    root_type: &str,
    src: &dyn TextSource,
) -> Result<String, SchemaError> {
    let (pkg, name) = split_type_name(root_type)?;
    let load = |key: &str| -> Result<MsgSpec, SchemaError> {
        let (p, n) = split_type_name(key)?;
        let text = src
            .msg_text(&format!("{p}/{n}"))
            .ok_or_else(|| SchemaError::Unknown(key.to_string()))?;
        parse_msg(p, n, text)
    };
    let root = load(&format!("{pkg}/{name}"))?;
    let mut refs: BTreeMap<String, MsgSpec> = BTreeMap::new();
    let mut queue: Vec<String> = root.dependencies().into_iter().collect();
    while let Some(d) = queue.pop() {
        if refs.contains_key(&d) {
            continue;
        }
        let spec = load(&d)?;
        queue.extend(spec.dependencies());
        refs.insert(d, spec);
    }
    // sorted by full type name "pkg/msg/Type": same order as "pkg/Type" only if packages differ
    // or names compare the same way, so sort explicitly by the full name.
    let mut refs: Vec<MsgSpec> = refs.into_values().collect();
    refs.sort_by_key(|s| format!("{}/msg/{}", s.package, s.name));
    let refs_json: Vec<String> = refs.iter().map(type_description_json).collect();
    Ok(format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        type_description_json(&root),
        refs_json.join(", ")
    ))
}

/// RIHS01 type hash (REP 2011) of `root_type`, e.g. `RIHS01_cc12fe83...` for
/// `geometry_msgs/msg/Vector3`.
pub fn type_hash(root_type: &str, src: &dyn TextSource) -> Result<String, SchemaError> {
    let json = hashable_type_description(root_type, src)?;
    Ok(format!("RIHS01_{}", sha256_hex(json.as_bytes())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_fields_defaults_constants_and_comments() {
        let text = "# comment\nbyte OK=0 # ok\nstring S=a#b\nfloat64 x 0  # default\n\
                    Point[<=3] pts\nstd_msgs/Header header\nstring<=8[4] names\nuint8[] data\n";
        let s = parse_msg("geometry_msgs", "X", text).unwrap();
        assert_eq!(
            s.field_signature(),
            vec![
                ("x".to_string(), "float64".to_string()),
                ("pts".into(), "geometry_msgs/Point[<=3]".into()),
                ("header".into(), "std_msgs/Header".into()),
                ("names".into(), "string<=8[4]".into()),
                ("data".into(), "uint8[]".into()),
            ]
        );
        assert_eq!(s.fields[0].default.as_deref(), Some("0"));
        assert_eq!(s.constants.len(), 2);
        assert_eq!(s.constants[0].name, "OK");
        assert_eq!(s.constants[0].value, "0");
        assert_eq!(s.constants[1].value, "a#b");
    }

    #[test]
    fn bad_lines_name_the_line() {
        let e = parse_msg("p", "T", "float64 x\nfloat64[3 y\n").unwrap_err();
        assert!(matches!(e, SchemaError::Syntax { line: 2, .. }), "{e}");
        let e = parse_msg("p", "T", "float64\n").unwrap_err();
        assert!(matches!(e, SchemaError::Syntax { line: 1, .. }), "{e}");
        let e = parse_msg("p", "T", "float64 9x\n").unwrap_err();
        assert!(matches!(e, SchemaError::Syntax { line: 1, .. }), "{e}");
    }

    #[test]
    fn definition_round_trip_on_a_small_tree() {
        let src = |k: &str| -> Option<&'static str> {
            match k {
                "a/Root" => Some("B b\nc/C c\nB[] more\n"),
                "a/B" => Some("c/C inner\n"),
                "c/C" => Some("float64 v\n"),
                _ => None,
            }
        };
        let text = full_definition("a/msg/Root", &src).unwrap();
        let expect = format!(
            "B b\nc/C c\nB[] more\n\n{DELIMITER}\nMSG: a/B\nc/C inner\n\n{DELIMITER}\nMSG: c/C\nfloat64 v\n"
        );
        assert_eq!(text, expect);
        let specs = parse_definition("a/msg/Root", &text).unwrap();
        let names: Vec<String> = specs
            .iter()
            .map(|s| format!("{}/{}", s.package, s.name))
            .collect();
        assert_eq!(names, ["a/Root", "a/B", "c/C"]);
        assert_eq!(specs[1].field_signature()[0].1, "c/C");
        assert!(matches!(
            full_definition("a/msg/Nope", &src),
            Err(SchemaError::Unknown(_))
        ));
    }
}

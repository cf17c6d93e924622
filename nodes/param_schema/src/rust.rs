//! The Rust module a schema generates: `declare_parameters` (every declaration: type, default, bounds,
//! read-only, description), the typed `Params` struct with a struct per group, its `Default` (the
//! schema's defaults) and its readers from a node's store and from a validator's proposed view.

use crate::schema::{DefaultValue, ParamKind, ParamSpec, Schema};

/// A group of the schema: its parameters and subgroups, in file order.
struct Group<'a> {
    /// Full dotted path of the group ("" for the node).
    path: String,
    items: Vec<Item<'a>>,
}

enum Item<'a> {
    Param(&'a ParamSpec),
    Group(Group<'a>),
}

fn tree(schema: &Schema) -> Group<'_> {
    let mut root = Group {
        path: String::new(),
        items: vec![],
    };
    for p in &schema.params {
        let parts: Vec<&str> = p.name.split('.').collect();
        let mut g = &mut root;
        for i in 0..parts.len() - 1 {
            let path = parts[..=i].join(".");
            let pos = g
                .items
                .iter()
                .position(|it| matches!(it, Item::Group(s) if s.path == path));
            let pos = match pos {
                Some(pos) => pos,
                None => {
                    g.items.push(Item::Group(Group {
                        path,
                        items: vec![],
                    }));
                    g.items.len() - 1
                }
            };
            g = match &mut g.items[pos] {
                Item::Group(s) => s,
                Item::Param(_) => unreachable!("a group position"),
            };
        }
        g.items.push(Item::Param(p));
    }
    root
}

fn last(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

fn camel(path: &str) -> String {
    path.split(['.', '_'])
        .map(|w| {
            let mut c = w.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

fn field(name: &str) -> String {
    const KEYWORDS: [&str; 20] = [
        "as", "break", "const", "continue", "crate", "else", "enum", "fn", "for", "if", "impl",
        "in", "loop", "match", "mod", "move", "ref", "static", "type", "use",
    ];
    if KEYWORDS.contains(&name) {
        format!("r#{name}")
    } else {
        name.to_string()
    }
}

fn rust_type(k: ParamKind) -> &'static str {
    match k {
        ParamKind::Bool => "bool",
        ParamKind::Int => "i64",
        ParamKind::Double => "f64",
        ParamKind::String => "String",
        ParamKind::BoolArray => "Vec<bool>",
        ParamKind::IntArray => "Vec<i64>",
        ParamKind::DoubleArray => "Vec<f64>",
        ParamKind::StringArray => "Vec<String>",
    }
}

/// An f64 as a Rust literal that reads back to the same value.
pub(crate) fn f64_literal(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'i', 'N']) {
        s
    } else {
        s + ".0"
    }
}

fn list<T>(v: &[T], f: impl Fn(&T) -> String) -> String {
    v.iter().map(f).collect::<Vec<_>>().join(", ")
}

/// The default as the argument of `Param::<type>(name, default)`.
fn declare_arg(d: &DefaultValue) -> String {
    match d {
        DefaultValue::Bool(b) => b.to_string(),
        DefaultValue::Int(i) => i.to_string(),
        DefaultValue::Double(x) => f64_literal(*x),
        DefaultValue::String(s) => format!("{s:?}"),
        DefaultValue::BoolArray(v) => format!("&[{}]", list(v, |b| b.to_string())),
        DefaultValue::IntArray(v) => format!("&[{}]", list(v, |i| i.to_string())),
        DefaultValue::DoubleArray(v) => format!("&[{}]", list(v, |x| f64_literal(*x))),
        DefaultValue::StringArray(v) => format!("&[{}]", list(v, |s| format!("{s:?}"))),
    }
}

/// The default as a value of the struct's field.
fn value_expr(d: &DefaultValue) -> String {
    match d {
        DefaultValue::String(s) => format!("{s:?}.to_string()"),
        DefaultValue::BoolArray(_) | DefaultValue::IntArray(_) | DefaultValue::DoubleArray(_) => {
            format!("vec![{}]", &declare_arg(d)[2..declare_arg(d).len() - 1])
        }
        DefaultValue::StringArray(v) => {
            format!("vec![{}]", list(v, |s| format!("{s:?}.to_string()")))
        }
        _ => declare_arg(d),
    }
}

fn constructor(k: ParamKind) -> &'static str {
    match k {
        ParamKind::Bool => "bool",
        ParamKind::Int => "i64",
        ParamKind::Double => "f64",
        ParamKind::String => "string",
        ParamKind::BoolArray => "bool_array",
        ParamKind::IntArray => "i64_array",
        ParamKind::DoubleArray => "f64_array",
        ParamKind::StringArray => "string_array",
    }
}

fn declaration(p: &ParamSpec) -> String {
    let mut s = format!(
        "Param::{}({:?}, {})",
        constructor(p.kind),
        p.name,
        declare_arg(&p.default)
    );
    if let Some((lo, hi)) = p.bounds {
        s += &match p.kind {
            ParamKind::Int => format!(".int_range({}, {}, 0)", lo as i64, hi as i64),
            _ => format!(".range({}, {}, 0.0)", f64_literal(lo), f64_literal(hi)),
        };
    }
    if !p.one_of.is_empty() {
        s += &format!(".one_of(&[{}])", list(&p.one_of, |v| format!("{v:?}")));
    }
    if p.read_only {
        s += ".read_only()";
    }
    s += &format!(".description({:?})", p.description);
    if !p.additional_constraints.is_empty() {
        s += &format!(".constraints({:?})", p.additional_constraints);
    }
    s
}

fn doc(p: &ParamSpec) -> String {
    let mut d = format!(
        "`{}` ({}{}): {}",
        p.name,
        p.kind.name(),
        if p.read_only { ", read-only" } else { "" },
        p.description
    );
    if !p.additional_constraints.is_empty() {
        d += &format!(" ({})", p.additional_constraints);
    }
    d
}

fn structs(g: &Group, name: &str, out: &mut String) {
    if g.path.is_empty() {
        out.push_str(
            "/// Every parameter of the node, typed; [`Params::default`] holds the schema's defaults.\n",
        );
    } else {
        out.push_str(&format!("/// The parameters `{}.*`.\n", g.path));
    }
    out.push_str(&format!(
        "#[derive(Debug, Clone, PartialEq)]\npub struct {name} {{\n"
    ));
    for it in &g.items {
        match it {
            Item::Param(p) => out.push_str(&format!(
                "    /// {}\n    pub {}: {},\n",
                doc(p).replace('\n', " "),
                field(last(&p.name)),
                rust_type(p.kind)
            )),
            Item::Group(s) => out.push_str(&format!(
                "    /// The group `{}`.\n    pub {}: {},\n",
                s.path,
                field(last(&s.path)),
                camel(&s.path)
            )),
        }
    }
    out.push_str("}\n\n");
    for it in &g.items {
        if let Item::Group(s) = it {
            structs(s, &camel(&s.path), out);
        }
    }
}

/// The struct literal of a group, each parameter's value from `value(param)`.
fn literal(g: &Group, name: &str, value: &dyn Fn(&ParamSpec) -> String, indent: usize) -> String {
    let pad = " ".repeat(indent + 4);
    let mut s = format!("{name} {{\n");
    for it in &g.items {
        match it {
            Item::Param(p) => {
                s += &format!("{pad}{}: {},\n", field(last(&p.name)), value(p));
            }
            Item::Group(sub) => {
                s += &format!(
                    "{pad}{}: {},\n",
                    field(last(&sub.path)),
                    literal(sub, &camel(&sub.path), value, indent + 4)
                );
            }
        }
    }
    s + &" ".repeat(indent) + "}"
}

/// The module generated from `schema` (read from `schema_path`, named in the header).
pub fn module(schema: &Schema, schema_path: &str) -> String {
    let root = tree(schema);
    let mut out = format!(
        "// @generated by `cargo run -p coop_param_schema -- --write` from {schema_path}: edit the schema, not this file.\n\
         //! The `{node}` node's parameters, typed, from its schema `{schema_path}`: the declarations (type,\n\
         //! default, bounds, read-only, description), the [`Params`] struct and its readers. The README's\n\
         //! parameter table and the role-default file are generated from the same schema.\n\n\
         // a schema's default is its number as written (1.5707963267948966, not FRAC_PI_2)\n\
         #![allow(clippy::approx_constant)]\n\n\
         use coop_runtime::params::{{Param, ParamRead, ParamStore, ParamView}};\n\
         use coop_runtime::{{NodeBuilder, RuntimeError}};\n\n",
        node = schema.node
    );
    out += "/// Every parameter of the schema, declared (type, default, bounds, read-only, description).\npub fn declarations() -> Vec<Param> {\n    vec![\n";
    for p in &schema.params {
        out += &format!("        {},\n", declaration(p));
    }
    out += "    ]\n}\n\n";
    out += "/// Declares every parameter of the schema on a node.\npub fn declare_parameters(b: NodeBuilder) -> NodeBuilder {\n    declarations().into_iter().fold(b, NodeBuilder::declare)\n}\n\n";
    structs(&root, "Params", &mut out);
    out += &format!(
        "impl Default for Params {{\n    fn default() -> Params {{\n        {}\n    }}\n}}\n\n",
        literal(&root, "Params", &|p| value_expr(&p.default), 8)
    );
    out += &format!(
        "impl Params {{\n    /// Reads every parameter from a node's store (after its files and overrides) or from the\n    /// state a validator is asked to accept.\n    pub fn read<R: ParamRead>(r: &R) -> Result<Params, R::Error> {{\n        Ok({})\n    }}\n\n",
        literal(&root, "Params", &|p| format!("r.read({:?})?", p.name), 8)
    );
    out += "    /// Reads every parameter from a node's store.\n    pub fn from_store(s: &ParamStore) -> Result<Params, RuntimeError> {\n        Params::read(s)\n    }\n\n";
    out += "    /// Reads every parameter of the state a validator is asked to accept.\n    pub fn from_view(v: &ParamView<'_>) -> Result<Params, String> {\n        Params::read(v)\n    }\n}\n";
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn literals_read_back_and_groups_become_structs() {
        assert_eq!(f64_literal(1.0), "1.0");
        assert_eq!(f64_literal(1e-5), "1e-5");
        assert_eq!(f64_literal(-0.39), "-0.39");
        assert_eq!(camel("grasp_estimation"), "GraspEstimation");
        assert_eq!(camel("world.grasp"), "WorldGrasp");
        let s = Schema::parse(
            Path::new("t.yaml"),
            "n:\n  type_: {type: int, default_value: 3, description: d, validation: {bounds<>: [0, 9]}}\n  g:\n    loop: {type: string_array, default_value: [a], read_only: true, description: e}\n",
        )
        .unwrap();
        let m = module(&s, "t.yaml");
        assert!(
            m.contains("Param::i64(\"type_\", 3).int_range(0, 9, 0).description(\"d\")"),
            "{m}"
        );
        assert!(
            m.contains("Param::string_array(\"g.loop\", &[\"a\"]).read_only().description(\"e\")"),
            "{m}"
        );
        assert!(m.contains("pub r#loop: Vec<String>,"), "{m}");
        assert!(m.contains("pub g: G,"), "{m}");
        assert!(m.contains("r#loop: r.read(\"g.loop\")?,"), "{m}");
        assert!(m.contains("r#loop: vec![\"a\".to_string()],"), "{m}");
    }
}

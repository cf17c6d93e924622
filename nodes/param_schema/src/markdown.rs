//! A schema as the README's parameter table: name, type, default, valid values, read-only, description.

use crate::schema::{DefaultValue, ParamSpec, Schema};

fn number(x: f64) -> String {
    crate::rust::f64_literal(x)
}

/// The default as a user writes it in a parameter file.
pub fn default_text(d: &DefaultValue) -> String {
    let join = |v: Vec<String>| format!("[{}]", v.join(", "));
    match d {
        DefaultValue::Bool(b) => b.to_string(),
        DefaultValue::Int(i) => i.to_string(),
        DefaultValue::Double(x) => number(*x),
        DefaultValue::String(s) if s.is_empty() => "\"\"".to_string(),
        DefaultValue::String(s) => s.clone(),
        DefaultValue::BoolArray(v) => join(v.iter().map(|b| b.to_string()).collect()),
        DefaultValue::IntArray(v) => join(v.iter().map(|i| i.to_string()).collect()),
        DefaultValue::DoubleArray(v) => join(v.iter().map(|x| number(*x)).collect()),
        DefaultValue::StringArray(v) => join(v.clone()),
    }
}

fn valid(p: &ParamSpec) -> String {
    let mut parts = vec![];
    if let Some((lo, hi)) = p.bounds {
        parts.push(match p.default {
            DefaultValue::Int(_) => format!("[{}, {}]", lo as i64, hi as i64),
            _ => format!("[{}, {}]", number(lo), number(hi)),
        });
    }
    if !p.one_of.is_empty() {
        parts.push(format!("one of {}", p.one_of.join(", ")));
    }
    if !p.additional_constraints.is_empty() {
        parts.push(p.additional_constraints.clone());
    }
    parts.join("; ")
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The table of one node, under a heading naming the node and its schema file.
pub fn table(schema: &Schema, title: &str, schema_path: &str) -> String {
    let mut out = format!(
        "### {title}\n\nSchema: `{schema_path}` ({} parameters).\n\n| Parameter | Type | Default | Valid | Read-only | Description |\n| --- | --- | --- | --- | --- | --- |\n",
        schema.params.len()
    );
    for p in &schema.params {
        out += &format!(
            "| `{}` | {} | `{}` | {} | {} | {} |\n",
            p.name,
            p.kind.name(),
            cell(&default_text(&p.default)),
            cell(&valid(p)),
            if p.read_only { "yes" } else { "" },
            cell(&p.description)
        );
    }
    out
}

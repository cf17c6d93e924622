//! Locating the cause of a URDF parse failure. urdf-rs reports only e.g. "invalid float literal"; this
//! scanner walks the tags, tracks the enclosing `<link>` / `<joint>` and names the first bad attribute with
//! its line. Used only after urdf-rs has rejected a document.

const FLOAT_ATTRS: &[(&str, &[&str])] = &[
    ("origin", &["xyz", "rpy"]),
    ("axis", &["xyz"]),
    ("limit", &["lower", "upper", "effort", "velocity"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("dynamics", &["damping", "friction"]),
];
const JOINT_TYPES: &[&str] = &[
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

fn attrs(tag: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find('=') {
        let name = rest[..eq].split_whitespace().last().unwrap_or("");
        let after = rest[eq + 1..].trim_start();
        let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            break;
        };
        let Some(end) = after[1..].find(q) else { break };
        out.push((name, &after[1..1 + end]));
        rest = &after[end + 2..];
    }
    out
}

/// `(line, element, reason)` of the first problem found, if any.
pub(crate) fn diagnose(xml: &str) -> Option<(usize, String, String)> {
    let mut context = String::from("robot");
    let mut pos = 0;
    while let Some(open) = xml[pos..].find('<') {
        let start = pos + open;
        let close = start + xml[start..].find('>')?;
        let tag = &xml[start + 1..close];
        pos = close + 1;
        if tag.starts_with('/') || tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        let name = tag
            .split_whitespace()
            .next()
            .unwrap_or("")
            .trim_end_matches('/');
        let line = xml[..start].matches('\n').count() + 1;
        let a = attrs(&tag[name.len()..]);
        let get = |k: &str| a.iter().find(|(n, _)| *n == k).map(|(_, v)| *v);
        match name {
            "link" | "joint" => {
                context = format!("{name} `{}`", get("name").unwrap_or("?"));
                if name == "joint" {
                    match get("type") {
                        None => return Some((line, context, "missing attribute `type`".into())),
                        Some(t) if !JOINT_TYPES.contains(&t) => {
                            return Some((line, context, format!("unknown joint type `{t}`")));
                        }
                        _ => {}
                    }
                }
            }
            _ => {
                if let Some((_, keys)) = FLOAT_ATTRS.iter().find(|(t, _)| *t == name) {
                    for k in keys.iter() {
                        if let Some(v) = get(k) {
                            if v.split_whitespace().any(|x| x.parse::<f64>().is_err()) {
                                return Some((
                                    line,
                                    format!("{context} <{name}>"),
                                    format!("attribute `{k}` = \"{v}\" is not a number list"),
                                ));
                            }
                        }
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_bad_float_and_type_with_line() {
        let xml = "<robot name=\"r\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"revolute\">\n<limit lower='x' upper=\"1\"/>\n</joint></robot>";
        let (line, el, reason) = diagnose(xml).unwrap();
        assert_eq!((line, el.as_str()), (4, "joint `j` <limit>"));
        assert!(reason.contains("lower"));
        let xml = "<robot name=\"r\"><joint name=\"k\" type=\"bogus\"/></robot>";
        let (_, el, reason) = diagnose(xml).unwrap();
        assert_eq!(el, "joint `k`");
        assert!(reason.contains("unknown joint type `bogus`"));
        assert!(diagnose("<robot name=\"r\"><link name=\"a\"/></robot>").is_none());
    }
}

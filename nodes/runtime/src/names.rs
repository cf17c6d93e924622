//! ROS name resolution: namespaces, `~`, relative and absolute names, remap rules
//! (design.ros2.org "Topic and Service name mapping").

use crate::args::RemapRule;
use crate::errors::NameError;

fn err(name: &str, reason: &str) -> NameError {
    NameError {
        name: name.to_string(),
        reason: reason.to_string(),
    }
}

/// Checks one name token: `[A-Za-z_][A-Za-z0-9_]*`.
fn check_token(full: &str, tok: &str) -> Result<(), NameError> {
    let mut chars = tok.chars();
    match chars.next() {
        None => return Err(err(full, "empty token (repeated or trailing '/')")),
        Some(c) if c.is_ascii_digit() => {
            return Err(err(full, "a token must not start with a digit"))
        }
        _ => {}
    }
    if tok.contains("__") {
        return Err(err(full, "repeated underscores ('__') are not allowed"));
    }
    if let Some(c) = tok
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(err(
            full,
            &format!("character '{c}' is not allowed (only A-Z a-z 0-9 _ /)"),
        ));
    }
    Ok(())
}

/// Validates an absolute, fully qualified name (`/a/b`).
pub fn validate_absolute(name: &str) -> Result<(), NameError> {
    let rest = name
        .strip_prefix('/')
        .ok_or_else(|| err(name, "must be absolute"))?;
    if rest.is_empty() {
        return Err(err(name, "'/' alone is not a topic name"));
    }
    for tok in rest.split('/') {
        check_token(name, tok)?;
    }
    Ok(())
}

/// Normalises and validates a node namespace: `arm1` -> `/arm1`, `/` stays `/`.
pub fn normalize_namespace(ns: &str) -> Result<String, NameError> {
    let ns = ns.trim();
    if ns.is_empty() || ns == "/" {
        return Ok("/".to_string());
    }
    let abs = if ns.starts_with('/') {
        ns.to_string()
    } else {
        format!("/{ns}")
    };
    if abs.ends_with('/') {
        return Err(err(ns, "a namespace must not end with '/'"));
    }
    validate_absolute(&abs)?;
    Ok(abs)
}

/// Validates a node base name (one token).
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    if name.contains('/') {
        return Err(err(name, "a node name must not contain '/'"));
    }
    check_token(name, name)
}

/// Expands a name against a node's namespace and name (no remapping).
pub fn expand(name: &str, namespace: &str, node: &str) -> Result<String, NameError> {
    if name.is_empty() {
        return Err(err(name, "empty name"));
    }
    let join = |ns: &str, rest: &str| {
        if ns == "/" {
            format!("/{rest}")
        } else {
            format!("{ns}/{rest}")
        }
    };
    let out = if name == "~" {
        join(namespace, node)
    } else if let Some(rest) = name.strip_prefix("~/") {
        join(&join(namespace, node), rest)
    } else if name.starts_with('~') {
        return Err(err(name, "'~' must be followed by '/'"));
    } else if name.starts_with('/') {
        name.to_string()
    } else {
        join(namespace, name)
    };
    if out.ends_with('/') {
        return Err(err(name, "must not end with '/'"));
    }
    validate_absolute(&out)?;
    Ok(out)
}

/// Resolves a topic name for a node: expand, then apply the first matching remap
/// rule (rules for other nodes and `__ns`/`__node` rules are skipped).
pub fn resolve_topic(
    name: &str,
    namespace: &str,
    node: &str,
    original_node: &str,
    remaps: &[RemapRule],
) -> Result<String, NameError> {
    let expanded = expand(name, namespace, node)?;
    for r in remaps {
        if r.from.starts_with("__") {
            continue;
        }
        if let Some(n) = &r.node {
            if n != original_node && n != node {
                continue;
            }
        }
        let from = expand(&r.from, namespace, node)?;
        if from == expanded {
            return expand(&r.to, namespace, node);
        }
    }
    Ok(expanded)
}

/// Applies `__ns` and `__node` rules: returns (namespace, node name).
pub fn resolve_node(
    default_name: &str,
    default_namespace: &str,
    remaps: &[RemapRule],
) -> Result<(String, String), NameError> {
    let mut ns = normalize_namespace(default_namespace)?;
    let mut name = default_name.to_string();
    validate_node_name(&name)?;
    for r in remaps {
        if r.node.as_deref().is_some_and(|n| n != default_name) {
            continue;
        }
        match r.from.as_str() {
            "__ns" => ns = normalize_namespace(&r.to)?,
            "__node" => {
                validate_node_name(&r.to)?;
                name = r.to.clone();
            }
            _ => {}
        }
    }
    Ok((ns, name))
}

/// Fully qualified node name `/ns/name`.
pub fn fully_qualified(namespace: &str, node: &str) -> String {
    if namespace == "/" {
        format!("/{node}")
    } else {
        format!("{namespace}/{node}")
    }
}

/// Logger name as rcl forms it: `ns.sub.node` without the leading slash.
pub fn logger_name(namespace: &str, node: &str) -> String {
    let fq = fully_qualified(namespace, node);
    fq.trim_start_matches('/').replace('/', ".")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(node: Option<&str>, from: &str, to: &str) -> RemapRule {
        RemapRule {
            node: node.map(str::to_string),
            from: from.into(),
            to: to.into(),
        }
    }

    #[test]
    fn expansion() {
        assert_eq!(expand("chatter", "/", "n").unwrap(), "/chatter");
        assert_eq!(expand("chatter", "/arm1", "n").unwrap(), "/arm1/chatter");
        assert_eq!(expand("/abs", "/arm1", "n").unwrap(), "/abs");
        assert_eq!(expand("~", "/arm1", "n").unwrap(), "/arm1/n");
        assert_eq!(expand("~/x/y", "/arm1", "n").unwrap(), "/arm1/n/x/y");
        assert_eq!(expand("~/x", "/", "n").unwrap(), "/n/x");
        assert!(expand("a//b", "/", "n").is_err());
        assert!(expand("a/", "/", "n").is_err());
        assert!(expand("1a", "/", "n").is_err());
        assert!(expand("a-b", "/", "n").is_err());
        assert!(expand("~x", "/", "n").is_err());
    }

    #[test]
    fn remaps() {
        let r = vec![
            rule(None, "chatter", "/talk"),
            rule(Some("other"), "input", "/nope"),
            rule(Some("demo"), "input", "remapped_in"),
        ];
        assert_eq!(
            resolve_topic("chatter", "/arm1", "demo", "demo", &r).unwrap(),
            "/talk"
        );
        assert_eq!(
            resolve_topic("/arm1/chatter", "/arm1", "demo", "demo", &r).unwrap(),
            "/talk"
        );
        assert_eq!(
            resolve_topic("input", "/arm1", "demo", "demo", &r).unwrap(),
            "/arm1/remapped_in"
        );
        assert_eq!(
            resolve_topic("other", "/arm1", "demo", "demo", &r).unwrap(),
            "/arm1/other"
        );
    }

    #[test]
    fn node_rules() {
        let r = vec![
            rule(None, "__ns", "arm2"),
            rule(Some("x"), "__node", "nope"),
            rule(Some("demo"), "__node", "renamed"),
        ];
        assert_eq!(
            resolve_node("demo", "/", &r).unwrap(),
            ("/arm2".to_string(), "renamed".to_string())
        );
        assert_eq!(logger_name("/arm2", "renamed"), "arm2.renamed");
        assert_eq!(logger_name("/", "n"), "n");
        assert!(resolve_node("bad/name", "/", &[]).is_err());
        assert!(normalize_namespace("/a/").is_err());
    }
}

//! ROS 2 parameter files (`/**:` / `/ns/node:` / `node:` keys, `ros__parameters`, nested
//! maps flattened with '.') and YAML values of `-p name:=value`.

use std::path::{Path, PathBuf};

use serde_yaml::Value;

use super::ParamValue;
use crate::errors::ParamError;

/// One `node-pattern: ros__parameters: {...}` section of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSection {
    pub file: PathBuf,
    /// The key as written (`/**`, `/arm1/demo`, `demo`).
    pub pattern: String,
    pub params: Vec<(String, ParamValue)>,
}

impl FileSection {
    /// Does the pattern contain a wildcard (`*` or `**`)?
    pub fn is_wildcard(&self) -> bool {
        self.pattern.contains('*')
    }
    /// Does the section apply to the node `/ns/name`?
    pub fn matches(&self, fqn: &str) -> bool {
        pattern_matches(&self.pattern, fqn)
    }
}

/// rcl's node-name patterns: `*` is one token, `**` any number of tokens; a key without
/// a leading '/' is taken as absolute.
pub fn pattern_matches(pattern: &str, fqn: &str) -> bool {
    let pat = pattern.strip_prefix('/').unwrap_or(pattern);
    let p: Vec<&str> = pat.split('/').collect();
    let n: Vec<&str> = fqn.trim_start_matches('/').split('/').collect();
    fn rec(p: &[&str], n: &[&str]) -> bool {
        match p.first() {
            None => n.is_empty(),
            Some(&"**") => (0..=n.len()).any(|k| rec(&p[1..], &n[k..])),
            Some(tok) => !n.is_empty() && (*tok == "*" || *tok == n[0]) && rec(&p[1..], &n[1..]),
        }
    }
    rec(&p, &n)
}

/// Reads a parameter file.
pub fn load_file(path: &Path) -> Result<Vec<FileSection>, ParamError> {
    let text = std::fs::read_to_string(path).map_err(|e| ParamError::FileFormat {
        file: path.to_path_buf(),
        reason: format!("cannot read: {e}"),
    })?;
    parse_file(path, &text)
}

/// Parses a parameter file's text (`path` only names it in errors).
pub fn parse_file(path: &Path, text: &str) -> Result<Vec<FileSection>, ParamError> {
    let fmt = |reason: String| ParamError::FileFormat {
        file: path.to_path_buf(),
        reason,
    };
    let doc: Value = serde_yaml::from_str(text).map_err(|e| fmt(format!("YAML: {e}")))?;
    let top = match doc {
        Value::Mapping(m) => m,
        Value::Null => return Ok(vec![]),
        _ => return Err(fmt("the top level must be a map of node names".into())),
    };
    let mut out = vec![];
    for (k, v) in top {
        let pattern = k
            .as_str()
            .ok_or_else(|| fmt(format!("node key {k:?} is not a string")))?
            .to_string();
        let sec = match v {
            Value::Mapping(m) => m,
            _ => {
                return Err(fmt(format!(
                    "node '{pattern}': expected a map with 'ros__parameters'"
                )))
            }
        };
        let mut params = vec![];
        let mut has_params = false;
        for (sk, sv) in sec {
            match sk.as_str() {
                Some("ros__parameters") => {
                    has_params = true;
                    let mut flat = vec![];
                    flatten(&pattern, "", &sv, &mut flat).map_err(|(param, reason)| {
                        ParamError::FileValue {
                            file: path.to_path_buf(),
                            node: pattern.clone(),
                            param,
                            reason,
                        }
                    })?;
                    params.extend(flat);
                }
                // Nested namespaces: `ns: node: ros__parameters:` (rcl accepts this form).
                Some(sub) => {
                    let nested = format!("{}/{}", pattern.trim_end_matches('/'), sub);
                    let mut m = serde_yaml::Mapping::new();
                    m.insert(Value::String(nested), sv);
                    let text = serde_yaml::to_string(&Value::Mapping(m))
                        .map_err(|e| fmt(e.to_string()))?;
                    out.extend(parse_file(path, &text)?);
                }
                None => return Err(fmt(format!("node '{pattern}': non-string key {sk:?}"))),
            }
        }
        if has_params {
            out.push(FileSection {
                file: path.to_path_buf(),
                pattern,
                params,
            });
        }
    }
    Ok(out)
}

fn flatten(
    node: &str,
    prefix: &str,
    v: &Value,
    out: &mut Vec<(String, ParamValue)>,
) -> Result<(), (String, String)> {
    let map = match v {
        Value::Mapping(m) => m,
        Value::Null => return Ok(()),
        _ => {
            return Err((
                prefix.to_string(),
                format!("'ros__parameters' of '{node}' must be a map"),
            ))
        }
    };
    for (k, v) in map {
        let key = k
            .as_str()
            .map(str::to_string)
            .or_else(|| k.as_i64().map(|i| i.to_string()))
            .ok_or_else(|| (format!("{prefix}{k:?}"), "non-string key".to_string()))?;
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match v {
            Value::Mapping(_) => flatten(node, &name, v, out)?,
            _ => {
                let pv = value_from_yaml(v).map_err(|r| (name.clone(), r))?;
                out.push((name, pv));
            }
        }
    }
    Ok(())
}

/// Converts a YAML value to a parameter value, as rcl_yaml_param_parser does (no implicit
/// int -> double conversion; arrays must be homogeneous).
pub fn value_from_yaml(v: &Value) -> Result<ParamValue, String> {
    Ok(match v {
        Value::Bool(b) => ParamValue::Boolean(*b),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                ParamValue::Integer(i)
            } else if let Some(f) = n.as_f64() {
                ParamValue::Double(f)
            } else {
                return Err(format!("number {n} does not fit an int64 or a double"));
            }
        }
        Value::String(s) => ParamValue::String(s.clone()),
        Value::Sequence(seq) => {
            if seq.is_empty() {
                return Err("empty arrays have no type; give at least one element".into());
            }
            let kinds: Vec<ParamValue> = seq
                .iter()
                .map(|e| match e {
                    Value::Sequence(_) | Value::Mapping(_) => {
                        Err("nested arrays/maps inside an array are not parameters".to_string())
                    }
                    _ => value_from_yaml(e),
                })
                .collect::<Result<_, _>>()?;
            let mixed = || {
                format!(
                    "array elements must all be of one type (bool, integer, double or string), got {:?}",
                    seq
                )
            };
            match &kinds[0] {
                ParamValue::Boolean(_) => ParamValue::BooleanArray(
                    kinds
                        .iter()
                        .map(|k| match k {
                            ParamValue::Boolean(b) => Ok(*b),
                            _ => Err(mixed()),
                        })
                        .collect::<Result<_, _>>()?,
                ),
                ParamValue::Integer(_) => ParamValue::IntegerArray(
                    kinds
                        .iter()
                        .map(|k| match k {
                            ParamValue::Integer(i) => Ok(*i),
                            _ => Err(mixed()),
                        })
                        .collect::<Result<_, _>>()?,
                ),
                ParamValue::Double(_) => ParamValue::DoubleArray(
                    kinds
                        .iter()
                        .map(|k| match k {
                            ParamValue::Double(d) => Ok(*d),
                            _ => Err(mixed()),
                        })
                        .collect::<Result<_, _>>()?,
                ),
                ParamValue::String(_) => ParamValue::StringArray(
                    kinds
                        .iter()
                        .map(|k| match k {
                            ParamValue::String(s) => Ok(s.clone()),
                            _ => Err(mixed()),
                        })
                        .collect::<Result<_, _>>()?,
                ),
                _ => return Err(mixed()),
            }
        }
        Value::Null => return Err("no value (null)".into()),
        Value::Mapping(_) => return Err("a map is not a parameter value".into()),
        Value::Tagged(t) => return Err(format!("YAML tag {} is not supported", t.tag)),
    })
}

/// The value of `-p name:=VALUE`: parsed as YAML; what is not valid YAML is a string.
pub fn value_from_cli(text: &str) -> Result<ParamValue, String> {
    match serde_yaml::from_str::<Value>(text) {
        Ok(Value::Null) if text.trim().is_empty() => Err("empty value".into()),
        Ok(v) => value_from_yaml(&v),
        Err(_) => Ok(ParamValue::String(text.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
/**:
  ros__parameters:
    use_sim_time: true
    gains:
      kp: 1.5
      kd: [1.0, 2.0]
/arm1/demo:
  ros__parameters:
    stiffness: 300.0
    names: [a, b]
demo:
  ros__parameters:
    enabled: false
arm2:
  demo:
    ros__parameters:
      count: 3
"#;

    #[test]
    fn sections_flattened() {
        let s = parse_file(Path::new("x.yaml"), FILE).unwrap();
        assert_eq!(s.len(), 4);
        assert_eq!(s[0].pattern, "/**");
        assert!(s[0].is_wildcard());
        assert_eq!(
            s[0].params,
            vec![
                ("use_sim_time".to_string(), ParamValue::Boolean(true)),
                ("gains.kp".to_string(), ParamValue::Double(1.5)),
                (
                    "gains.kd".to_string(),
                    ParamValue::DoubleArray(vec![1.0, 2.0])
                ),
            ]
        );
        assert!(s[1].matches("/arm1/demo") && !s[1].matches("/arm2/demo"));
        assert!(s[2].matches("/demo") && !s[2].matches("/arm1/demo"));
        assert_eq!(s[3].pattern, "arm2/demo");
        assert!(s[3].matches("/arm2/demo"));
        assert_eq!(
            s[1].params[1].1,
            ParamValue::StringArray(vec!["a".into(), "b".into()])
        );
    }

    #[test]
    fn patterns() {
        assert!(pattern_matches("/**", "/a/b/c"));
        assert!(pattern_matches("/**", "/n"));
        assert!(pattern_matches("/*/demo", "/arm1/demo"));
        assert!(!pattern_matches("/*/demo", "/demo"));
        assert!(pattern_matches("/**/demo", "/demo"));
        assert!(pattern_matches("/**/demo", "/a/b/demo"));
        assert!(!pattern_matches("/**/demo", "/a/b/other"));
    }

    #[test]
    fn bad_files_name_the_parameter() {
        let e = parse_file(
            Path::new("bad.yaml"),
            "/**:\n  ros__parameters:\n    k: [1, 2.5]\n",
        )
        .unwrap_err();
        match e {
            ParamError::FileValue { param, file, .. } => {
                assert_eq!(param, "k");
                assert_eq!(file, PathBuf::from("bad.yaml"));
            }
            other => panic!("{other:?}"),
        }
        let e = parse_file(Path::new("bad.yaml"), "/**: [1,\n").unwrap_err();
        assert!(e.to_string().contains("bad.yaml"), "{e}");
        assert!(parse_file(Path::new("b.yaml"), "- 1\n").is_err());
        assert!(parse_file(Path::new("b.yaml"), "n:\n  ros__parameters:\n    x: ~\n").is_err());
    }

    #[test]
    fn cli_values() {
        assert_eq!(value_from_cli("1e3").unwrap(), ParamValue::Double(1000.0));
        assert_eq!(value_from_cli("-4").unwrap(), ParamValue::Integer(-4));
        assert_eq!(
            value_from_cli("[true, false]").unwrap(),
            ParamValue::BooleanArray(vec![true, false])
        );
        assert_eq!(
            value_from_cli("a:b").unwrap(),
            ParamValue::String("a:b".into())
        );
        assert!(value_from_cli("").is_err());
    }
}

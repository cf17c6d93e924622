//! World files that build on others: `extends: [base.yaml, overlay.yaml]`.
//!
//! A world file may name, under `extends`, one file or a list of files (relative to its own directory). Each
//! is read (with its own `extends`, recursively), merged over the one before it, and the file's own keys are
//! merged over them all: mappings key by key, lists element by element (a longer list adds its extra
//! elements), anything else replaced (`~` too: it removes an optional model). So a profile is written once
//! and applied to any world with the same arms and platforms: `params/world_paper_hardware.yaml` is
//! `extends: [world_paper.yaml, hardware_paper_team.yaml]`, the paper's world under the hardware profile's
//! models, and a scenario's world takes the same overlay.
//!
//! A relative `urdf_dir` is taken relative to the file that writes it, before the merge. Within one file,
//! YAML anchors and `<<` merge keys write a repeated block once; a top-level `definitions` mapping holds
//! anchors only and is dropped after the merge.
//!
//! ```
//! use coop_world::world_file::merge;
//! let mut base: serde_yaml::Value = serde_yaml::from_str("a: {x: 1, y: 2}\nl: [{p: 1}, {p: 2}]\nk: 3").unwrap();
//! let over: serde_yaml::Value = serde_yaml::from_str("a: {y: 5}\nl: [{}, {q: 7}, {p: 9}]\nk: ~").unwrap();
//! merge(&mut base, over);
//! let want: serde_yaml::Value =
//!     serde_yaml::from_str("a: {x: 1, y: 5}\nl: [{p: 1}, {p: 2, q: 7}, {p: 9}]\nk: ~").unwrap();
//! assert_eq!(base, want);
//! ```

use std::path::{Path, PathBuf};

use serde_yaml::Value;

use crate::errors::WorldError;

/// The key naming the files a world file builds on.
pub const EXTENDS: &str = "extends";
/// The top-level key of a file's anchor definitions (dropped after the merge).
pub const DEFINITIONS: &str = "definitions";

/// Deepest chain of `extends` followed (a cycle is refused before this).
const MAX_DEPTH: usize = 16;

/// Merges `over` into `base`: mappings key by key, sequences element by element, anything else replaced.
pub fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (Value::Sequence(b), Value::Sequence(o)) => {
            for (i, v) in o.into_iter().enumerate() {
                match b.get_mut(i) {
                    Some(slot) => merge(slot, v),
                    None => b.push(v),
                }
            }
        }
        (b, o) => *b = o,
    }
}

fn file_error(path: &Path, reason: impl Into<String>) -> WorldError {
    WorldError::File {
        file: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The URDF directory of a world file in `file_dir` that writes `written` (or none): a relative one is
/// relative to the file's directory, none is that directory (the one rule; `WorldConfig::from_yaml_file`
/// uses it too).
pub fn urdf_dir_of(file_dir: &Path, written: Option<&Path>) -> PathBuf {
    match written {
        Some(d) if d.is_relative() => file_dir.join(d),
        Some(d) => d.to_path_buf(),
        None => file_dir.to_path_buf(),
    }
}

/// The YAML of the world file `path` with every file it extends merged in, its `urdf_dir` made absolute
/// (relative to the file that wrote it; the file's own directory when none did).
pub fn load(path: &Path) -> Result<Value, WorldError> {
    let mut chain = vec![];
    let mut v = load_inner(path, &mut chain)?;
    if let Value::Mapping(m) = &mut v {
        if !m.contains_key("urdf_dir") {
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let d = urdf_dir_of(&dir, None);
            m.insert("urdf_dir".into(), d.display().to_string().into());
        }
    }
    Ok(v)
}

fn load_inner(path: &Path, chain: &mut Vec<PathBuf>) -> Result<Value, WorldError> {
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if chain.contains(&canonical) || chain.len() >= MAX_DEPTH {
        return Err(file_error(
            path,
            format!(
                "'{EXTENDS}' goes round in a circle: {}",
                chain
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(" -> ")
            ),
        ));
    }
    chain.push(canonical);
    let text =
        std::fs::read_to_string(path).map_err(|e| file_error(path, format!("cannot read: {e}")))?;
    let mut own: Value =
        serde_yaml::from_str(&text).map_err(|e| file_error(path, e.to_string()))?;
    own.apply_merge()
        .map_err(|e| file_error(path, format!("'<<' merge key: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let Value::Mapping(m) = &mut own else {
        return Err(file_error(path, "a world file is a mapping"));
    };
    m.remove(DEFINITIONS);
    if let Some(Value::String(d)) = m.get("urdf_dir") {
        let d = urdf_dir_of(&dir, Some(Path::new(d)));
        m.insert("urdf_dir".into(), d.display().to_string().into());
    }
    let bases: Vec<String> = match m.remove(EXTENDS) {
        None => vec![],
        Some(Value::String(s)) => vec![s],
        Some(Value::Sequence(l)) => l
            .into_iter()
            .map(|x| match x {
                Value::String(s) => Ok(s),
                other => Err(file_error(
                    path,
                    format!("'{EXTENDS}' lists file names, got {other:?}"),
                )),
            })
            .collect::<Result<_, _>>()?,
        Some(other) => {
            return Err(file_error(
                path,
                format!("'{EXTENDS}' is a file name or a list of them, got {other:?}"),
            ))
        }
    };
    let mut merged = Value::Mapping(Default::default());
    for b in bases {
        let v = load_inner(&dir.join(&b), chain)?;
        merge(&mut merged, v);
    }
    merge(&mut merged, own);
    chain.pop();
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("coop_world_file_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn files_extend_in_order_and_the_own_keys_win() {
        let d = dir("order");
        std::fs::write(d.join("base.yaml"), "a: 1\nb: {x: 1}\nurdf_dir: ../u\n").unwrap();
        std::fs::write(d.join("over.yaml"), "a: 2\nb: {y: 2}\n").unwrap();
        std::fs::write(
            d.join("top.yaml"),
            "extends: [base.yaml, over.yaml]\nb: {x: 3}\n",
        )
        .unwrap();
        let v = load(&d.join("top.yaml")).unwrap();
        assert_eq!(v["a"], Value::from(2));
        assert_eq!(v["b"]["x"], Value::from(3));
        assert_eq!(v["b"]["y"], Value::from(2));
        assert!(v.get(EXTENDS).is_none());
        // the base's relative urdf_dir is the base's
        assert_eq!(
            v["urdf_dir"],
            Value::from(d.join("../u").display().to_string())
        );
        // a single name works too
        std::fs::write(d.join("one.yaml"), "extends: base.yaml\n").unwrap();
        assert_eq!(load(&d.join("one.yaml")).unwrap()["a"], Value::from(1));
        // anchors in `definitions`, merge keys: written once, expanded, the definitions dropped
        std::fs::write(
            d.join("anchors.yaml"),
            "extends: base.yaml\ndefinitions:\n  w: &w {r: 1, s: 2}\nl: [{<<: *w, s: 3}, *w]\n",
        )
        .unwrap();
        let v = load(&d.join("anchors.yaml")).unwrap();
        assert!(v.get(DEFINITIONS).is_none());
        let want: Value = serde_yaml::from_str("[{r: 1, s: 3}, {r: 1, s: 2}]").unwrap();
        assert_eq!(v["l"], want);
    }

    #[test]
    fn a_circle_a_missing_base_and_a_bad_extends_are_errors_naming_the_file() {
        let d = dir("errors");
        std::fs::write(d.join("a.yaml"), "extends: b.yaml\n").unwrap();
        std::fs::write(d.join("b.yaml"), "extends: a.yaml\n").unwrap();
        let e = load(&d.join("a.yaml")).unwrap_err().to_string();
        assert!(e.contains("circle"), "{e}");
        std::fs::write(d.join("c.yaml"), "extends: nowhere.yaml\n").unwrap();
        let e = load(&d.join("c.yaml")).unwrap_err().to_string();
        assert!(
            e.contains("nowhere.yaml") && e.contains("cannot read"),
            "{e}"
        );
        std::fs::write(d.join("n.yaml"), "extends: 3\n").unwrap();
        let e = load(&d.join("n.yaml")).unwrap_err().to_string();
        assert!(e.contains("n.yaml") && e.contains("file name"), "{e}");
    }
}

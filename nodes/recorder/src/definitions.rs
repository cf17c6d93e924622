//! Message definitions (the MCAP schema text) for the types seen on the wire: coop_msgs'
//! registry first, then `.msg` files under the `msg_paths` share directories
//! (`DIR/PKG/msg/TYPE.msg`, the layout ROS installs), so a type this suite does not define
//! can still be recorded when its `.msg` files are at hand. Like rosbag2 (which finds
//! definitions through the ament index), `<prefix>/share` of every `AMENT_PREFIX_PATH` entry
//! is searched too, after `msg_paths`; entries that do not exist there are ignored.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use coop_msgs::schema::{self, TextSource};

use crate::errors::RecorderError;

/// Definition text and RIHS01 hash of one type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Definition {
    pub text: String,
    pub type_hash: String,
    /// Where the text came from: `coop_msgs` or the `.msg` file's directory.
    pub source: String,
}

/// Resolves `pkg/msg/Type` to its full `ros2msg` definition.
#[derive(Debug, Default)]
pub struct Definitions {
    files: HashMap<String, (String, PathBuf)>,
}

impl TextSource for Definitions {
    fn msg_text(&self, pkg_type: &str) -> Option<&str> {
        coop_msgs::find_type(pkg_type)
            .map(|t| t.msg_text)
            .or_else(|| self.files.get(pkg_type).map(|(t, _)| t.as_str()))
    }
}

impl Definitions {
    /// Loads every `PKG/msg/*.msg` under each directory (an unreadable one is an error).
    pub fn load(dirs: &[PathBuf]) -> Result<Definitions, RecorderError> {
        let mut d = Definitions::default();
        for dir in dirs {
            d.load_dir(dir)?;
        }
        Ok(d)
    }

    /// [`Self::load`], then the `share` directories of `AMENT_PREFIX_PATH` (if set; missing
    /// or unreadable ones are skipped).
    pub fn load_with_ament(dirs: &[PathBuf]) -> Result<Definitions, RecorderError> {
        let mut d = Self::load(dirs)?;
        if let Some(paths) = std::env::var_os("AMENT_PREFIX_PATH") {
            for prefix in std::env::split_paths(&paths) {
                let share = prefix.join("share");
                if share.is_dir() {
                    let _ = d.load_dir(&share);
                }
            }
        }
        Ok(d)
    }

    fn load_dir(&mut self, dir: &Path) -> Result<(), RecorderError> {
        let err = |p: &Path, e: std::io::Error| RecorderError::MsgPath {
            path: p.to_path_buf(),
            reason: e.to_string(),
        };
        for pkg in fs::read_dir(dir).map_err(|e| err(dir, e))? {
            let pkg = pkg.map_err(|e| err(dir, e))?.path();
            let msg_dir = pkg.join("msg");
            let Some(pkg_name) = pkg.file_name().and_then(|s| s.to_str()) else {
                continue;
            };
            if !msg_dir.is_dir() {
                continue;
            }
            for f in fs::read_dir(&msg_dir).map_err(|e| err(&msg_dir, e))? {
                let f = f.map_err(|e| err(&msg_dir, e))?.path();
                if f.extension().and_then(|e| e.to_str()) != Some("msg") {
                    continue;
                }
                let Some(stem) = f.file_stem().and_then(|s| s.to_str()) else {
                    continue;
                };
                let text = fs::read_to_string(&f).map_err(|e| err(&f, e))?;
                self.files
                    .entry(format!("{pkg_name}/{stem}"))
                    .or_insert((text, msg_dir.clone()));
            }
        }
        Ok(())
    }

    /// Number of `.msg` files loaded from the search directories.
    pub fn file_count(&self) -> usize {
        self.files.len()
    }

    /// The definition of `type_name` (`pkg/msg/Type`), or why there is none.
    pub fn resolve(&self, type_name: &str) -> Result<Definition, String> {
        if coop_msgs::find_type(type_name).is_some() {
            let text = coop_msgs::definition_of(type_name).map_err(|e| e.to_string())?;
            let type_hash = coop_msgs::type_hash_of(type_name).map_err(|e| e.to_string())?;
            return Ok(Definition {
                text,
                type_hash,
                source: "coop_msgs".into(),
            });
        }
        let (pkg, ty) = schema::split_type_name(type_name).map_err(|e| e.to_string())?;
        let Some((_, dir)) = self.files.get(&format!("{pkg}/{ty}")) else {
            return Err(format!(
                "type {type_name} is not known to coop_msgs and no .msg file for it is under msg_paths"
            ));
        };
        let text = schema::full_definition(type_name, self).map_err(|e| e.to_string())?;
        // a hash the registry cannot compute (e.g. an unusual field) is left empty, as rosbag2
        // does for types without a description
        let type_hash = schema::type_hash(type_name, self).unwrap_or_default();
        Ok(Definition {
            text,
            type_hash,
            source: dir.display().to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_and_files() {
        let tmp = std::env::temp_dir().join(format!("coop_recorder_defs_{}", std::process::id()));
        let _ = fs::remove_dir_all(&tmp);
        fs::create_dir_all(tmp.join("my_pkg/msg")).unwrap();
        fs::write(
            tmp.join("my_pkg/msg/Thing.msg"),
            "std_msgs/Header header\nmy_pkg/Part[] parts\n",
        )
        .unwrap();
        fs::write(tmp.join("my_pkg/msg/Part.msg"), "float64 x\n").unwrap();
        let d = Definitions::load(std::slice::from_ref(&tmp)).unwrap();
        assert_eq!(d.file_count(), 2);
        let w = d.resolve("geometry_msgs/msg/WrenchStamped").unwrap();
        assert_eq!(w.source, "coop_msgs");
        assert_eq!(
            w.text,
            coop_msgs::definition_of("geometry_msgs/msg/WrenchStamped").unwrap()
        );
        let t = d.resolve("my_pkg/msg/Thing").unwrap();
        assert!(t.text.starts_with("std_msgs/Header header\n"));
        assert!(
            t.text.contains("\nMSG: my_pkg/Part\nfloat64 x\n"),
            "{}",
            t.text
        );
        assert!(t.text.contains("\nMSG: std_msgs/Header\n"));
        assert!(t.type_hash.starts_with("RIHS01_"));
        let e = d.resolve("other_pkg/msg/Nope").unwrap_err();
        assert!(e.contains("not known"), "{e}");
        let e = Definitions::load(&[tmp.join("missing")]).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        fs::remove_dir_all(&tmp).unwrap();
    }
}

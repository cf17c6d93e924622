//! What to record and where: ROS parameters of the recorder node (and a short command-line
//! form in the style of `ros2 bag record`).

use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use coop_msgs::bag::{BagOptions, Compression};
use coop_runtime::args::ParamRule;
use coop_runtime::params::{Param, ParamStore, ParamValue};
use coop_runtime::record_tap::WhenFull;
use regex::Regex;

use crate::errors::RecorderError;

/// Default node name.
pub const DEFAULT_NAME: &str = "recorder";

/// Parameter names.
pub mod names {
    pub const OUTPUT: &str = "output";
    pub const TOPICS: &str = "topics";
    pub const ALL: &str = "all";
    pub const REGEX: &str = "regex";
    pub const EXCLUDE: &str = "exclude";
    pub const COMPRESSION: &str = "compression";
    pub const CHUNK_SIZE: &str = "chunk_size";
    pub const FLUSH_INTERVAL: &str = "flush_interval";
    pub const QUEUE_DEPTH: &str = "queue_depth";
    pub const DISCOVERY_PERIOD: &str = "discovery_period";
    pub const MSG_PATHS: &str = "msg_paths";
    pub const RELIABILITY: &str = "reliability";
    pub const SUMMARY_FILE: &str = "summary_file";
    pub const QUEUE_FULL: &str = "queue_full";
}

/// Every parameter of the recorder node (its schema `nodes/recorder/parameters.yaml`).
pub fn declarations() -> Vec<Param> {
    crate::parameters_generated::declarations()
}

/// Which topics to record.
#[derive(Debug, Clone)]
pub struct Selection {
    pub all: bool,
    pub topics: Vec<String>,
    pub regex: Option<Regex>,
    pub exclude: Option<Regex>,
}

impl Selection {
    /// The explicitly requested topics that `seen` says never appeared.
    pub fn never_seen(&self, seen: impl Fn(&str) -> bool) -> Vec<String> {
        self.topics.iter().filter(|t| !seen(t)).cloned().collect()
    }

    /// Whether `topic` (absolute ROS name) is to be recorded.
    pub fn selects(&self, topic: &str) -> bool {
        if self.topics.iter().any(|t| t == topic) {
            return true;
        }
        let wanted = self.all || self.regex.as_ref().is_some_and(|r| r.is_match(topic));
        wanted && !self.exclude.as_ref().is_some_and(|r| r.is_match(topic))
    }
}

/// The recorder's configuration.
#[derive(Debug, Clone)]
pub struct RecorderConfig {
    pub output: PathBuf,
    pub selection: Selection,
    pub bag: BagOptions,
    pub queue_depth: i32,
    pub discovery_period: Duration,
    pub msg_paths: Vec<PathBuf>,
    /// Subscribe best effort even to reliable publishers.
    pub best_effort: bool,
    /// Where the per-topic counts go at the end ([`crate::RecordSummary::to_json`]).
    pub summary_file: Option<PathBuf>,
    /// In a container: what a publish does when its topic's batch is full.
    pub queue_full: WhenFull,
    /// The team's publish counts ([`coop_runtime::published`]), read at the end.
    pub publisher_counts: Option<PathBuf>,
}

fn whole(param: &str, re: &str) -> Result<Option<Regex>, RecorderError> {
    if re.is_empty() {
        return Ok(None);
    }
    Regex::new(&format!("^(?:{re})$"))
        .map(Some)
        .map_err(|e| RecorderError::config(param, format!("bad regex '{re}': {e}")))
}

fn absolute(t: &str) -> Result<String, RecorderError> {
    let t = t.trim();
    let abs = if t.starts_with('/') {
        t.to_string()
    } else {
        format!("/{t}")
    };
    if abs.len() < 2
        || abs.ends_with('/')
        || abs.contains("//")
        || abs.contains(char::is_whitespace)
    {
        return Err(RecorderError::config(
            names::TOPICS,
            format!("'{t}' is not a topic name"),
        ));
    }
    Ok(abs)
}

/// `rosbag2_YYYY_MM_DD-HH_MM_SS` (UTC), as `ros2 bag record` names a bag by default.
pub fn default_bag_name(now: SystemTime) -> String {
    let secs = now
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // civil-from-days (H. Hinnant)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "rosbag2_{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

impl RecorderConfig {
    /// Reads and checks the parameters.
    pub fn from_params(p: &ParamStore) -> Result<RecorderConfig, RecorderError> {
        use names::*;
        let p = crate::parameters_generated::Params::from_store(p)?;
        let all = p.all;
        let topics = p
            .topics
            .iter()
            .map(|t| absolute(t))
            .collect::<Result<Vec<_>, _>>()?;
        let regex = whole(REGEX, &p.regex)?;
        let exclude = whole(EXCLUDE, &p.exclude)?;
        if all && (!topics.is_empty() || regex.is_some()) {
            return Err(RecorderError::config(
                ALL,
                "all:=true records every topic; do not combine it with topics or regex",
            ));
        }
        if !all && topics.is_empty() && regex.is_none() {
            return Err(RecorderError::config(
                TOPICS,
                "nothing to record: give topics:=[/a,/b], regex:='/arm.*' or all:=true",
            ));
        }
        let compression = match p.compression.as_str() {
            "zstd" => Compression::Zstd,
            "lz4" => Compression::Lz4,
            "none" | "" => Compression::None,
            other => {
                return Err(RecorderError::config(
                    COMPRESSION,
                    format!("'{other}' is not one of zstd, lz4, none"),
                ))
            }
        };
        let best_effort = match p.reliability.as_str() {
            "auto" | "" => false,
            "best_effort" => true,
            other => {
                return Err(RecorderError::config(
                    RELIABILITY,
                    format!("'{other}' is not one of auto, best_effort"),
                ))
            }
        };
        let when_full = &p.queue_full;
        let queue_full = WhenFull::parse(when_full).ok_or_else(|| {
            RecorderError::config(
                QUEUE_FULL,
                format!("'{when_full}' is not one of wait, drop"),
            )
        })?;
        let summary_file = Some(p.summary_file.clone())
            .filter(|f| !f.is_empty())
            .map(PathBuf::from);
        let output = match p.output.clone() {
            o if o.is_empty() => PathBuf::from(default_bag_name(SystemTime::now())),
            o => PathBuf::from(o),
        };
        Ok(RecorderConfig {
            output,
            selection: Selection {
                all,
                topics,
                regex,
                exclude,
            },
            bag: BagOptions {
                compression,
                chunk_size: p.chunk_size as u64,
                flush_interval: Duration::from_secs_f64(p.flush_interval),
            },
            queue_depth: p.queue_depth as i32,
            discovery_period: Duration::from_secs_f64(p.discovery_period),
            msg_paths: p.msg_paths.iter().map(PathBuf::from).collect(),
            best_effort,
            summary_file,
            queue_full,
            publisher_counts: Some(p.publisher_counts.clone())
                .filter(|f| !f.is_empty())
                .map(PathBuf::from),
        })
    }
}

/// The short form `recorder_node [-o DIR] [-a] [-e REGEX] [-x REGEX] [TOPIC...]` (the user
/// arguments outside `--ros-args`), turned into parameter rules applied after `-p`.
pub fn short_form_rules(user_args: &[String]) -> Result<Vec<ParamRule>, RecorderError> {
    let mut rules = vec![];
    let mut topics = vec![];
    let mut i = 0;
    let rule = |name: &str, value: ParamValue| ParamRule {
        node: None,
        name: name.to_string(),
        value,
    };
    while i < user_args.len() {
        let a = user_args[i].as_str();
        let mut value = |flag: &str| -> Result<String, RecorderError> {
            i += 1;
            user_args
                .get(i)
                .cloned()
                .ok_or_else(|| RecorderError::config(flag, "expects a value"))
        };
        match a {
            "-o" | "--output" => rules.push(rule(names::OUTPUT, ParamValue::String(value(a)?))),
            "-a" | "--all" => rules.push(rule(names::ALL, ParamValue::Boolean(true))),
            "-e" | "--regex" => rules.push(rule(names::REGEX, ParamValue::String(value(a)?))),
            "-x" | "--exclude" => rules.push(rule(names::EXCLUDE, ParamValue::String(value(a)?))),
            "-h" | "--help" => {
                return Err(RecorderError::config("--help", USAGE));
            }
            f if f.starts_with('-') => {
                return Err(RecorderError::config(f, format!("unknown option\n{USAGE}")))
            }
            t => topics.push(t.to_string()),
        }
        i += 1;
    }
    if !topics.is_empty() {
        rules.push(rule(names::TOPICS, ParamValue::StringArray(topics)));
    }
    Ok(rules)
}

/// Command-line help.
pub const USAGE: &str = "usage: recorder_node [-o DIR] [-a] [-e REGEX] [-x REGEX] [TOPIC...] \
[--ros-args -p output:=DIR -p topics:=[/a,/b] | -p all:=true | -p regex:='/arm.*' ...]";

#[cfg(test)]
mod tests {
    use super::*;
    use coop_runtime::RosArgs;

    fn store(args: &[&str]) -> Result<ParamStore, coop_runtime::ParamError> {
        let mut ra = RosArgs::parse(args).unwrap();
        ra.params
            .extend(short_form_rules(&ra.user_args).expect("short form"));
        ParamStore::build(
            "/recorder",
            &["recorder"],
            declarations(),
            None,
            &[],
            &ra.params,
        )
    }

    #[test]
    fn ros_params() {
        let p = store(&[
            "--ros-args",
            "-p",
            "output:=/tmp/x",
            "-p",
            "topics:=[/a, b/c]",
        ])
        .unwrap();
        let c = RecorderConfig::from_params(&p).unwrap();
        assert_eq!(c.output, PathBuf::from("/tmp/x"));
        assert_eq!(c.selection.topics, vec!["/a", "/b/c"]);
        assert!(c.selection.selects("/a") && c.selection.selects("/b/c"));
        assert!(!c.selection.selects("/b"));
        assert_eq!(c.bag.compression, Compression::Zstd);
        assert_eq!(c.bag.flush_interval, Duration::from_secs(1));

        let p = store(&[
            "--ros-args",
            "-p",
            "regex:=/arm.*",
            "-p",
            "exclude:=.*/wrench",
        ])
        .unwrap();
        let c = RecorderConfig::from_params(&p).unwrap();
        assert!(c.selection.selects("/arm1/joint_states"));
        assert!(!c.selection.selects("/arm1/wrench"));
        assert!(
            !c.selection.selects("/x/arm1"),
            "regex matches the whole name"
        );

        let p = store(&["--ros-args", "-p", "all:=true", "-p", "exclude:=/rosout"]).unwrap();
        let c = RecorderConfig::from_params(&p).unwrap();
        assert!(c.selection.selects("/anything") && !c.selection.selects("/rosout"));
        assert!(c.output.to_string_lossy().starts_with("rosbag2_"));
    }

    #[test]
    fn short_form() {
        let p = store(&["-o", "bagdir", "/a", "/b"]).unwrap();
        let c = RecorderConfig::from_params(&p).unwrap();
        assert_eq!(c.output, PathBuf::from("bagdir"));
        assert_eq!(c.selection.topics, vec!["/a", "/b"]);
        let p = store(&["-a"]).unwrap();
        assert!(RecorderConfig::from_params(&p).unwrap().selection.all);
        assert!(short_form_rules(&["-q".to_string()]).is_err());
        assert!(short_form_rules(&["-o".to_string()]).is_err());
    }

    #[test]
    fn errors_name_the_parameter() {
        let e = RecorderConfig::from_params(&store(&[]).unwrap()).unwrap_err();
        assert!(e.to_string().contains("nothing to record"), "{e}");
        let e = RecorderConfig::from_params(
            &store(&["--ros-args", "-p", "all:=true", "-p", "topics:=[/a]"]).unwrap(),
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("parameter 'all'"), "{e}");
        let e = RecorderConfig::from_params(&store(&["--ros-args", "-p", "regex:=(("]).unwrap())
            .unwrap_err();
        assert!(e.to_string().contains("bad regex"), "{e}");
        let e = RecorderConfig::from_params(
            &store(&["--ros-args", "-p", "all:=true", "-p", "compression:=gzip"]).unwrap(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("compression"), "{e}");
        assert!(store(&["--ros-args", "-p", "flush_interval:=5.0"]).is_err());
        let e = RecorderConfig::from_params(
            &store(&[
                "--ros-args",
                "-p",
                "all:=true",
                "-p",
                "reliability:=reliable",
            ])
            .unwrap(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("reliability"), "{e}");
        let c = RecorderConfig::from_params(
            &store(&[
                "--ros-args",
                "-p",
                "all:=true",
                "-p",
                "reliability:=best_effort",
            ])
            .unwrap(),
        )
        .unwrap();
        assert!(c.best_effort);
    }

    #[test]
    fn bag_name() {
        // 2026-12-12 23:16:03 UTC
        let t = UNIX_EPOCH + Duration::from_secs(1_797_117_363);
        assert_eq!(default_bag_name(t), "rosbag2_2026_12_12-23_16_03");
        assert_eq!(default_bag_name(UNIX_EPOCH), "rosbag2_1970_01_01-00_00_00");
    }
}

//! The ROS 2 command line, parsed as rcl parses it.
//!
//! `prog [user args] --ros-args [ROS args] [--] [user args] [--ros-args ...]`.
//! Inside a `--ros-args` section: `-r/--remap [node:]from:=to`, `-p/--param [node:]name:=value`,
//! `--params-file FILE`, `--log-level [logger:=]LEVEL`, `-e/--enclave E`, and the
//! `--enable-*/--disable-*` logging switches. A `--` closes the section. Anything else
//! inside a section is an error with a reason, as in rcl.

use std::path::PathBuf;

use crate::errors::ArgsError;
use crate::params::ParamValue;

/// Logging severity (the values of rcl_interfaces/msg/Log).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum LogLevel {
    Debug = 10,
    Info = 20,
    Warn = 30,
    Error = 40,
    Fatal = 50,
}

impl LogLevel {
    /// Parses `debug`, `INFO`, ... (case-insensitive, as rcl does).
    pub fn parse(s: &str) -> Result<LogLevel, ArgsError> {
        match s.to_ascii_lowercase().as_str() {
            "debug" => Ok(LogLevel::Debug),
            "info" => Ok(LogLevel::Info),
            "warn" | "warning" => Ok(LogLevel::Warn),
            "error" => Ok(LogLevel::Error),
            "fatal" => Ok(LogLevel::Fatal),
            _ => Err(ArgsError::BadLogLevel(s.to_string())),
        }
    }

    /// Upper-case name as rclcpp prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            LogLevel::Debug => "DEBUG",
            LogLevel::Info => "INFO",
            LogLevel::Warn => "WARN",
            LogLevel::Error => "ERROR",
            LogLevel::Fatal => "FATAL",
        }
    }

    pub(crate) fn from_u8(v: u8) -> LogLevel {
        match v {
            0..=10 => LogLevel::Debug,
            11..=20 => LogLevel::Info,
            21..=30 => LogLevel::Warn,
            31..=40 => LogLevel::Error,
            _ => LogLevel::Fatal,
        }
    }
}

/// A `-r [node:]from:=to` rule. `from` may be `__ns`, `__node` (or `__name`).
#[derive(Debug, Clone, PartialEq)]
pub struct RemapRule {
    /// Only for the node whose (original) name is this.
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// A `-p [node:]name:=value` rule; the value is read as YAML, like rcl does.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRule {
    pub node: Option<String>,
    pub name: String,
    pub value: ParamValue,
}

/// The ROS part of a command line, plus the user arguments around it.
#[derive(Debug, Clone, PartialEq)]
pub struct RosArgs {
    pub remaps: Vec<RemapRule>,
    pub params: Vec<ParamRule>,
    pub params_files: Vec<PathBuf>,
    /// Default level (`--log-level LEVEL`).
    pub log_level: Option<LogLevel>,
    /// Per-logger levels (`--log-level name:=LEVEL`).
    pub logger_levels: Vec<(String, LogLevel)>,
    pub enclave: Option<String>,
    pub rosout_logs: bool,
    pub stdout_logs: bool,
    /// Arguments outside `--ros-args` sections (program name excluded).
    pub user_args: Vec<String>,
}

impl Default for RosArgs {
    fn default() -> Self {
        RosArgs {
            remaps: vec![],
            params: vec![],
            params_files: vec![],
            log_level: None,
            logger_levels: vec![],
            enclave: None,
            rosout_logs: true,
            stdout_logs: true,
            user_args: vec![],
        }
    }
}

impl RosArgs {
    /// Parses the process arguments (`std::env::args()`, the program name skipped).
    pub fn from_env() -> Result<RosArgs, ArgsError> {
        let args: Vec<String> = std::env::args().skip(1).collect();
        RosArgs::parse(&args)
    }

    /// Parses arguments (without the program name).
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<RosArgs, ArgsError> {
        let mut out = RosArgs::default();
        let mut in_ros = false;
        let mut i = 0;
        let next = |i: &mut usize, flag: &str| -> Result<String, ArgsError> {
            *i += 1;
            args.get(*i)
                .map(|s| s.as_ref().to_string())
                .ok_or_else(|| ArgsError::MissingValue(flag.to_string()))
        };
        while i < args.len() {
            let a = args[i].as_ref();
            if a == "--ros-args" {
                in_ros = true;
            } else if !in_ros {
                out.user_args.push(a.to_string());
            } else {
                match a {
                    "--" => in_ros = false,
                    "-r" | "--remap" => {
                        let v = next(&mut i, a)?;
                        out.remaps.push(parse_remap(&v)?);
                    }
                    "-p" | "--param" => {
                        let v = next(&mut i, a)?;
                        out.params.push(parse_param(&v)?);
                    }
                    "--params-file" => {
                        let v = next(&mut i, a)?;
                        out.params_files.push(PathBuf::from(v));
                    }
                    "--log-level" => {
                        let v = next(&mut i, a)?;
                        match v.split_once(":=") {
                            Some((logger, lvl)) => {
                                if logger.is_empty() {
                                    return Err(ArgsError::BadLogLevel(v.clone()));
                                }
                                out.logger_levels
                                    .push((logger.to_string(), LogLevel::parse(lvl)?))
                            }
                            None => out.log_level = Some(LogLevel::parse(&v)?),
                        }
                    }
                    "-e" | "--enclave" => out.enclave = Some(next(&mut i, a)?),
                    "--log-config-file" | "--log-file-name" => {
                        next(&mut i, a)?;
                    }
                    "--enable-rosout-logs" => out.rosout_logs = true,
                    "--disable-rosout-logs" => out.rosout_logs = false,
                    "--enable-stdout-logs" => out.stdout_logs = true,
                    "--disable-stdout-logs" => out.stdout_logs = false,
                    "--enable-external-lib-logs" | "--disable-external-lib-logs" => {}
                    other => return Err(ArgsError::UnknownFlag(other.to_string())),
                }
            }
            i += 1;
        }
        Ok(out)
    }

    /// Level for a logger: its own `--log-level name:=L`, else the default, else Info.
    pub fn level_for(&self, logger: &str) -> LogLevel {
        level_for(&self.logger_levels, self.log_level, logger)
    }
}

/// Splits an optional `node:` prefix off a rule (a `:` before the `:=`).
fn split_node_prefix(lhs: &str) -> (Option<String>, &str) {
    match lhs.split_once(':') {
        Some((node, rest)) if !node.is_empty() => (Some(node.to_string()), rest),
        _ => (None, lhs),
    }
}

fn parse_remap(rule: &str) -> Result<RemapRule, ArgsError> {
    let bad = |reason: &str| ArgsError::BadRemap {
        rule: rule.to_string(),
        reason: reason.to_string(),
    };
    let (lhs, to) = rule
        .split_once(":=")
        .ok_or_else(|| bad("expected from:=to"))?;
    let (node, from) = split_node_prefix(lhs);
    if from.is_empty() {
        return Err(bad("empty 'from' side"));
    }
    if to.is_empty() {
        return Err(bad("empty 'to' side"));
    }
    let from = if from == "__name" { "__node" } else { from };
    Ok(RemapRule {
        node,
        from: from.to_string(),
        to: to.to_string(),
    })
}

fn parse_param(rule: &str) -> Result<ParamRule, ArgsError> {
    let bad = |reason: String| ArgsError::BadParam {
        rule: rule.to_string(),
        reason,
    };
    let (lhs, value) = rule
        .split_once(":=")
        .ok_or_else(|| bad("expected name:=value".into()))?;
    let (node, name) = split_node_prefix(lhs);
    if name.is_empty() {
        return Err(bad("empty parameter name".into()));
    }
    let value = crate::params::yaml::value_from_cli(value).map_err(bad)?;
    Ok(ParamRule {
        node,
        name: name.to_string(),
        value,
    })
}

/// The rule of `--log-level`: a logger's own `name:=L` (the last one given), else the default level, else
/// Info.
pub(crate) fn level_for(
    logger_levels: &[(String, LogLevel)],
    default: Option<LogLevel>,
    logger: &str,
) -> LogLevel {
    logger_levels
        .iter()
        .rev()
        .find(|(n, _)| n == logger)
        .map(|(_, l)| *l)
        .or(default)
        .unwrap_or(LogLevel::Info)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_and_terminators() {
        let a = RosArgs::parse(&[
            "user1",
            "--ros-args",
            "-r",
            "__ns:=/arm1",
            "-p",
            "stiffness:=250.0",
            "--params-file",
            "f.yaml",
            "--",
            "user2",
            "--ros-args",
            "--log-level",
            "debug",
            "-r",
            "talker:chatter:=/other",
        ])
        .unwrap();
        assert_eq!(a.user_args, vec!["user1", "user2"]);
        assert_eq!(a.remaps.len(), 2);
        assert_eq!(a.remaps[0].from, "__ns");
        assert_eq!(a.remaps[0].to, "/arm1");
        assert_eq!(a.remaps[1].node.as_deref(), Some("talker"));
        assert_eq!(a.params[0].value, ParamValue::Double(250.0));
        assert_eq!(a.params_files, vec![PathBuf::from("f.yaml")]);
        assert_eq!(a.log_level, Some(LogLevel::Debug));
    }

    #[test]
    fn param_values_are_yaml() {
        let a = RosArgs::parse(&[
            "--ros-args",
            "-p",
            "a:=5",
            "-p",
            "b:=true",
            "-p",
            "c:=[1.0, 2.5]",
            "-p",
            "d:=hello",
            "-p",
            "n:e:='5'",
        ])
        .unwrap();
        let v: Vec<_> = a.params.iter().map(|p| p.value.clone()).collect();
        assert_eq!(
            v,
            vec![
                ParamValue::Integer(5),
                ParamValue::Boolean(true),
                ParamValue::DoubleArray(vec![1.0, 2.5]),
                ParamValue::String("hello".into()),
                ParamValue::String("5".into()),
            ]
        );
        assert_eq!(a.params[4].node.as_deref(), Some("n"));
    }

    #[test]
    fn errors_have_reasons() {
        assert_eq!(
            RosArgs::parse(&["--ros-args", "--frobnicate"]).unwrap_err(),
            ArgsError::UnknownFlag("--frobnicate".into())
        );
        assert_eq!(
            RosArgs::parse(&["--ros-args", "-p"]).unwrap_err(),
            ArgsError::MissingValue("-p".into())
        );
        assert!(matches!(
            RosArgs::parse(&["--ros-args", "-r", "chatter"]).unwrap_err(),
            ArgsError::BadRemap { .. }
        ));
        assert!(matches!(
            RosArgs::parse(&["--ros-args", "--log-level", "loud"]).unwrap_err(),
            ArgsError::BadLogLevel(_)
        ));
        // Outside a section, anything goes (user arguments).
        assert!(RosArgs::parse(&["--frobnicate"]).is_ok());
    }

    #[test]
    fn logger_levels() {
        let a = RosArgs::parse(&["--ros-args", "--log-level", "arm1.demo:=warn"]).unwrap();
        assert_eq!(a.level_for("arm1.demo"), LogLevel::Warn);
        assert_eq!(a.level_for("other"), LogLevel::Info);
    }
}

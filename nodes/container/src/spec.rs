//! The container's command line.
//!
//! ```text
//! coop_container [--rt auto|off] [--executor single|threads] [--ros-args GLOBAL... --]
//!     --node KIND [--ros-args NODE-ARGS...] [--]
//!     --node KIND [--ros-args NODE-ARGS...] ...
//! ```
//! Each `--node` starts a node of component KIND; its `--ros-args` section (the same
//! arguments its own binary takes: `-r __ns:=/arm1`, `-r __node:=x`, remaps, `--params-file`,
//! `-p`, `--log-level`) applies to that node only. Global `--ros-args` before the first
//! `--node` apply to every node (rclcpp's global arguments).

use coop_runtime::RosArgs;

/// Real-time scheduling policy for the node threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RtPolicy {
    /// SCHED_FIFO for sim/arm/coordinator threads of nodes in `mode:=realtime`, with a
    /// warning when refused.
    Auto,
    /// Never.
    Off,
    /// SCHED_FIFO for those threads whatever their mode (lockstep benchmarks).
    Always,
    /// As `Auto`, and the node threads of lockstep nodes on SCHED_BATCH (no privilege needed):
    /// a woken node does not preempt its sender, so a step's batched outputs reach each node in
    /// one wake-up. Measured here: fastest on an idle machine, but under other CPU load a
    /// SCHED_BATCH thread waits for the running task's slice on every wake-up (lockstep fell
    /// from 6.5x to under 1x real time beside parallel builds), so it is not the default.
    Batch,
}

/// How the container runs its nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExecutorKind {
    /// One thread for the whole container (rclcpp's component container with its default
    /// SingleThreadedExecutor): every node that can run in turns ([`coop_runtime::Spin`]) on
    /// it, woken by one shared notify; a node that only has a blocking loop still gets a thread.
    #[default]
    Single,
    /// A thread per node.
    Threads,
}

impl ExecutorKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ExecutorKind::Single => "single",
            ExecutorKind::Threads => "threads",
        }
    }
}

/// One node of a container.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSpec {
    pub kind: String,
    pub args: RosArgs,
}

/// The whole container.
#[derive(Debug, Clone, PartialEq)]
pub struct ContainerSpec {
    pub global: RosArgs,
    pub rt: RtPolicy,
    pub executor: ExecutorKind,
    pub nodes: Vec<NodeSpec>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    #[error("coop_container: no --node given (usage: coop_container [--rt auto|off|always|batch] --node KIND [--ros-args ...] [-- --node KIND ...])")]
    NoNodes,
    #[error("coop_container: unknown component '{kind}' (known: {known})")]
    UnknownKind { kind: String, known: String },
    #[error("coop_container: '{0}' needs a value")]
    MissingValue(String),
    #[error("coop_container: bad --rt value '{0}' (expected auto, off, always or batch)")]
    BadRt(String),
    #[error("coop_container: bad --executor value '{0}' (expected single or threads)")]
    BadExecutor(String),
    #[error("coop_container: unexpected argument '{arg}' {place} (arguments of a node go in its --ros-args section)")]
    Unexpected { arg: String, place: String },
    #[error("coop_container: node {index} ('{kind}'): {reason}")]
    NodeArgs {
        index: usize,
        kind: String,
        reason: String,
    },
    #[error("coop_container: global --ros-args: {0}")]
    GlobalArgs(String),
}

impl ContainerSpec {
    /// Parses the arguments (program name excluded).
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<ContainerSpec, SpecError> {
        let args: Vec<&str> = args.iter().map(|s| s.as_ref()).collect();
        let mut rt = RtPolicy::Auto;
        let mut executor = ExecutorKind::default();
        let mut i = 0;
        // Container options and global ROS arguments, up to the first --node.
        let mut global: Vec<&str> = vec![];
        let mut in_ros = false;
        while i < args.len() && args[i] != "--node" {
            let a = args[i];
            if in_ros {
                if a == "--" {
                    in_ros = false;
                } else {
                    global.push(a);
                }
            } else if a == "--ros-args" {
                in_ros = true;
                global.push(a);
            } else if a == "--rt" {
                i += 1;
                let v = args.get(i).ok_or(SpecError::MissingValue("--rt".into()))?;
                rt = match *v {
                    "auto" => RtPolicy::Auto,
                    "off" => RtPolicy::Off,
                    "always" => RtPolicy::Always,
                    "batch" => RtPolicy::Batch,
                    other => return Err(SpecError::BadRt(other.into())),
                };
            } else if a == "--executor" {
                i += 1;
                let v = args
                    .get(i)
                    .ok_or(SpecError::MissingValue("--executor".into()))?;
                executor = match *v {
                    "single" => ExecutorKind::Single,
                    "threads" => ExecutorKind::Threads,
                    other => return Err(SpecError::BadExecutor(other.into())),
                };
            } else {
                return Err(SpecError::Unexpected {
                    arg: a.into(),
                    place: "before the first --node".into(),
                });
            }
            i += 1;
        }
        let global = RosArgs::parse(&global).map_err(|e| SpecError::GlobalArgs(e.to_string()))?;
        let mut nodes = vec![];
        while i < args.len() {
            // args[i] == "--node"
            i += 1;
            let kind = *args
                .get(i)
                .ok_or(SpecError::MissingValue("--node".into()))?;
            if !crate::components::KINDS.contains(&kind) {
                return Err(SpecError::UnknownKind {
                    kind: kind.into(),
                    known: crate::components::KINDS.join(", "),
                });
            }
            i += 1;
            let mut section: Vec<&str> = vec![];
            let mut in_ros = false;
            // `--node` is never a ROS argument: it always starts the next node.
            while i < args.len() && args[i] != "--node" {
                let a = args[i];
                if a == "--ros-args" {
                    in_ros = true;
                } else if a == "--" {
                    in_ros = false;
                } else if in_ros {
                    section.push(a);
                } else {
                    return Err(SpecError::Unexpected {
                        arg: a.into(),
                        place: format!("after --node {kind}"),
                    });
                }
                i += 1;
            }
            let mut full = vec!["--ros-args"];
            full.extend(section);
            let args = RosArgs::parse(&full).map_err(|e| SpecError::NodeArgs {
                index: nodes.len() + 1,
                kind: kind.into(),
                reason: e.to_string(),
            })?;
            nodes.push(NodeSpec {
                kind: kind.into(),
                args,
            });
        }
        if nodes.is_empty() {
            return Err(SpecError::NoNodes);
        }
        Ok(ContainerSpec {
            global,
            rt,
            executor,
            nodes,
        })
    }

    /// The command line that [`ContainerSpec::parse`] reads back (for launchers).
    pub fn to_args(&self) -> Vec<String> {
        let mut out = vec![];
        match self.rt {
            RtPolicy::Auto => {}
            RtPolicy::Off => out.extend(["--rt".to_string(), "off".into()]),
            RtPolicy::Always => out.extend(["--rt".to_string(), "always".into()]),
            RtPolicy::Batch => out.extend(["--rt".to_string(), "batch".into()]),
        }
        if self.executor != ExecutorKind::default() {
            out.extend(["--executor".to_string(), self.executor.as_str().into()]);
        }
        let g = ros_args_to_vec(&self.global);
        if !g.is_empty() {
            out.push("--ros-args".into());
            out.extend(g);
            out.push("--".into());
        }
        for n in &self.nodes {
            out.push("--node".into());
            out.push(n.kind.clone());
            let a = ros_args_to_vec(&n.args);
            if !a.is_empty() {
                out.push("--ros-args".into());
                out.extend(a);
                out.push("--".into());
            }
        }
        out
    }
}

/// The ROS arguments as a command line section (without `--ros-args`).
pub fn ros_args_to_vec(a: &RosArgs) -> Vec<String> {
    let mut out = vec![];
    for r in &a.remaps {
        out.push("-r".into());
        out.push(match &r.node {
            Some(n) => format!("{n}:{}:={}", r.from, r.to),
            None => format!("{}:={}", r.from, r.to),
        });
    }
    for f in &a.params_files {
        out.push("--params-file".into());
        out.push(f.display().to_string());
    }
    for p in &a.params {
        out.push("-p".into());
        let v = coop_runtime::params::ParamValue::clone(&p.value);
        let yaml = param_to_cli(&v);
        out.push(match &p.node {
            Some(n) => format!("{n}:{}:={yaml}", p.name),
            None => format!("{}:={yaml}", p.name),
        });
    }
    if let Some(l) = a.log_level {
        out.push("--log-level".into());
        out.push(l.as_str().to_ascii_lowercase());
    }
    for (n, l) in &a.logger_levels {
        out.push("--log-level".into());
        out.push(format!("{n}:={}", l.as_str().to_ascii_lowercase()));
    }
    if !a.rosout_logs {
        out.push("--disable-rosout-logs".into());
    }
    if !a.stdout_logs {
        out.push("--disable-stdout-logs".into());
    }
    out
}

fn param_to_cli(v: &coop_runtime::params::ParamValue) -> String {
    use coop_runtime::params::ParamValue as V;
    fn f(x: f64) -> String {
        let s = format!("{x:?}");
        s
    }
    match v {
        V::Boolean(b) => b.to_string(),
        V::Integer(i) => i.to_string(),
        V::Double(x) => f(*x),
        V::String(s) => format!("'{s}'"),
        V::BooleanArray(a) => format!(
            "[{}]",
            a.iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        V::IntegerArray(a) => format!(
            "[{}]",
            a.iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        V::DoubleArray(a) => format!(
            "[{}]",
            a.iter().map(|x| f(*x)).collect::<Vec<_>>().join(", ")
        ),
        V::StringArray(a) => format!(
            "[{}]",
            a.iter()
                .map(|s| format!("'{s}'"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        other => format!("{other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_node_sections() {
        let s = ContainerSpec::parse(&[
            "--rt",
            "off",
            "--ros-args",
            "--log-level",
            "warn",
            "--",
            "--node",
            "arm",
            "--ros-args",
            "-r",
            "__ns:=/arm1",
            "--params-file",
            "p.yaml",
            "--",
            "--node",
            "arm",
            "--ros-args",
            "-r",
            "__ns:=/arm2",
            "-p",
            "arm_id:=2",
            "--node",
            "base_coordinator",
        ])
        .unwrap();
        assert_eq!(s.rt, RtPolicy::Off);
        assert_eq!(s.executor, ExecutorKind::Single, "the default");
        assert_eq!(s.global.log_level, Some(coop_runtime::LogLevel::Warn));
        assert_eq!(s.nodes.len(), 3);
        assert_eq!(s.nodes[0].args.remaps[0].to, "/arm1");
        assert_eq!(s.nodes[0].args.params_files.len(), 1);
        assert_eq!(s.nodes[1].args.remaps[0].to, "/arm2");
        assert_eq!(s.nodes[1].args.params.len(), 1);
        assert_eq!(s.nodes[2].kind, "base_coordinator");
        assert!(s.nodes[2].args.remaps.is_empty());
        // Round trip through the launcher's writer.
        assert_eq!(ContainerSpec::parse(&s.to_args()).unwrap(), s);
        let t = ContainerSpec::parse(&["--executor", "threads", "--node", "arm"]).unwrap();
        assert_eq!(t.executor, ExecutorKind::Threads);
        assert_eq!(ContainerSpec::parse(&t.to_args()).unwrap(), t);
        assert_eq!(
            ContainerSpec::parse(&["--executor", "many", "--node", "arm"]).unwrap_err(),
            SpecError::BadExecutor("many".into())
        );
        assert_eq!(
            ContainerSpec::parse(&["--executor"]).unwrap_err(),
            SpecError::MissingValue("--executor".into())
        );
    }

    #[test]
    fn errors_name_the_node() {
        assert_eq!(
            ContainerSpec::parse::<&str>(&[]).unwrap_err(),
            SpecError::NoNodes
        );
        assert!(matches!(
            ContainerSpec::parse(&["--node", "teleporter"]).unwrap_err(),
            SpecError::UnknownKind { .. }
        ));
        let e = ContainerSpec::parse(&["--node", "arm", "--node", "arm", "--ros-args", "--bogus"])
            .unwrap_err();
        assert!(matches!(e, SpecError::NodeArgs { index: 2, .. }), "{e}");
        assert!(matches!(
            ContainerSpec::parse(&["--node", "arm", "stray"]).unwrap_err(),
            SpecError::Unexpected { .. }
        ));
    }
}

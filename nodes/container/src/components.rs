//! The component kinds a container can run: each node crate's `declare` + `XNode::new` +
//! `run` (or its turns, [`coop_runtime::Spin`]), behind one type so the container treats
//! them alike.

use std::sync::Arc;
use std::time::Instant;

use coop_runtime::{ExitStatus, NodeBuilder, NodeHandle, Spin, Turn};

/// Component kinds (the default node names of the node crates).
pub const KINDS: &[&str] = &[
    coop_arm_node::DEFAULT_NAME,
    coop_base_coordinator_node::DEFAULT_NAME,
    coop_object_trajectory_node::DEFAULT_NAME,
    coop_sim_bridge_node::DEFAULT_NAME,
    coop_internal_wrench_node::DEFAULT_NAME,
    coop_supervisor_node::DEFAULT_NAME,
    coop_markers_node::DEFAULT_NAME,
    coop_recorder::DEFAULT_NAME,
];

/// A node's failure: the message (naming file/parameter/reason) and the exit code its own
/// binary would have used (2 bad configuration, 1 runtime failure).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    pub message: String,
    pub exit_code: u8,
}

impl Failure {
    pub fn config(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            exit_code: 2,
        }
    }
}

/// A built node that runs in turns: the container's single-thread executor steps it, or it
/// runs alone on its thread ([`coop_runtime::spin_alone`]).
pub trait Stepped: Send {
    /// One non-blocking turn ([`Spin::spin_once`]).
    fn turn(&mut self, now: Instant) -> Result<Turn, Failure>;
    /// After its last turn (done, failed, or the shutdown came): what its `run()` does after
    /// its loop; the result is the node's (a failed turn's failure unless finishing fails worse).
    fn finish(self: Box<Self>) -> Result<(), Failure>;
}

impl Spin for Box<dyn Stepped> {
    type Error = Failure;
    fn spin_once(&mut self, now: Instant) -> Result<Turn, Failure> {
        self.turn(now)
    }
}

/// A node's [`Spin`], its finishing step and the error its last turn ended with (the finishing
/// step gets it: the sim bridge publishes STOPPED with the reason and writes its summary).
struct Steps<S, E, F> {
    node: S,
    error: Option<E>,
    finish: F,
}

impl<S, E, F> Stepped for Steps<S, E, F>
where
    S: Spin<Error = E> + Send,
    E: std::fmt::Display + ExitStatus + Send,
    F: FnOnce(S, Option<E>) -> Result<(), Failure> + Send,
{
    fn turn(&mut self, now: Instant) -> Result<Turn, Failure> {
        self.node.spin_once(now).map_err(|e| {
            let f = Failure {
                message: e.to_string(),
                exit_code: e.exit_code(),
            };
            self.error = Some(e);
            f
        })
    }
    fn finish(self: Box<Self>) -> Result<(), Failure> {
        let s = *self;
        (s.finish)(s.node, s.error)
    }
}

// The exit code a node error maps to is its binary's (coop_runtime::ExitStatus, one home with the binaries'
// coop_runtime::binary::node_main).
/// A node in turns with nothing to do after its loop.
pub fn stepped<S, E>(node: S) -> Box<dyn Stepped>
where
    S: Spin<Error = E> + Send + 'static,
    E: std::fmt::Display + ExitStatus + Send + 'static,
{
    Box::new(Steps {
        node,
        error: None,
        finish: |_, error: Option<E>| match error {
            Some(e) => Err(Failure {
                message: e.to_string(),
                exit_code: e.exit_code(),
            }),
            None => Ok(()),
        },
    })
}

/// A node in turns with a finishing step (a summary to write, ...), given the error of its last
/// turn if that failed.
pub fn stepped_with<S, E, F>(node: S, finish: F) -> Box<dyn Stepped>
where
    S: Spin<Error = E> + Send + 'static,
    E: std::fmt::Display + ExitStatus + Send + 'static,
    F: FnOnce(S, Option<E>) -> Result<(), Failure> + Send + 'static,
{
    Box::new(Steps {
        node,
        error: None,
        finish,
    })
}

/// A built node, ready to run.
pub enum Runner {
    /// Only a blocking loop: it runs on a thread of its own whatever the executor.
    Blocking(Box<dyn FnOnce() -> Result<(), Failure> + Send>),
    /// In turns: on the container's executor thread, or alone on its own thread.
    Stepped(Box<dyn Stepped>),
    /// Works on threads of its own from the start (the recorder's writer) and is finished
    /// after every other node of the container ended (so it sees all they published).
    Passive(Box<dyn FnOnce() -> Result<(), Failure> + Send>),
}

/// A component kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    Arm,
    BaseCoordinator,
    ObjectTrajectory,
    SimBridge,
    InternalWrench,
    /// The team supervisor ([`coop_supervisor_node::Supervisor`]): owns /team/status.
    Supervisor,
    /// The team drawn for RViz, Foxglove, Lichtblick ([`coop_markers_node::MarkersNode`]): /team/markers.
    Markers,
    /// The recorder as a component ([`coop_recorder::ContainerRecorder`]): built before the
    /// other nodes, finished after them.
    Recorder,
}

macro_rules! fail {
    ($e:expr) => {
        Failure {
            message: $e.to_string(),
            exit_code: $e.exit_code(),
        }
    };
}

impl Component {
    pub fn from_kind(kind: &str) -> Option<Component> {
        Some(match kind {
            coop_arm_node::DEFAULT_NAME => Component::Arm,
            coop_base_coordinator_node::DEFAULT_NAME => Component::BaseCoordinator,
            coop_object_trajectory_node::DEFAULT_NAME => Component::ObjectTrajectory,
            coop_sim_bridge_node::DEFAULT_NAME => Component::SimBridge,
            coop_internal_wrench_node::DEFAULT_NAME => Component::InternalWrench,
            coop_supervisor_node::DEFAULT_NAME => Component::Supervisor,
            coop_markers_node::DEFAULT_NAME => Component::Markers,
            coop_recorder::DEFAULT_NAME => Component::Recorder,
            _ => return None,
        })
    }

    pub fn default_name(self) -> &'static str {
        match self {
            Component::Arm => coop_arm_node::DEFAULT_NAME,
            Component::BaseCoordinator => coop_base_coordinator_node::DEFAULT_NAME,
            Component::ObjectTrajectory => coop_object_trajectory_node::DEFAULT_NAME,
            Component::SimBridge => coop_sim_bridge_node::DEFAULT_NAME,
            Component::InternalWrench => coop_internal_wrench_node::DEFAULT_NAME,
            Component::Supervisor => coop_supervisor_node::DEFAULT_NAME,
            Component::Markers => coop_markers_node::DEFAULT_NAME,
            Component::Recorder => coop_recorder::DEFAULT_NAME,
        }
    }

    /// The SCHED_FIFO priority of its thread on the 1 kHz path (None: normal priority).
    pub fn rt_priority(self) -> Option<i32> {
        use coop_runtime::realtime::priority;
        match self {
            Component::SimBridge => Some(priority::SIM),
            Component::Arm => Some(priority::CONTROL),
            // the desired twist of every step: on the 1 kHz path of every arm
            // the supervisor's heartbeat is every coordinator's fail safe
            // the live internal wrench is the supervisor's force limit
            Component::BaseCoordinator
            | Component::ObjectTrajectory
            | Component::Supervisor
            | Component::InternalWrench => Some(priority::COORDINATION),
            Component::Markers | Component::Recorder => None,
        }
    }

    /// Does it run in turns ([`coop_runtime::Spin`]), so the single-thread executor can step
    /// it? (The others get a thread of their own.)
    pub fn is_stepped(self) -> bool {
        matches!(
            self,
            Component::Arm
                | Component::BaseCoordinator
                | Component::ObjectTrajectory
                | Component::SimBridge
                | Component::InternalWrench
                | Component::Supervisor
                | Component::Markers
        )
    }

    /// Declares the component's parameters.
    pub fn declare(self, b: NodeBuilder) -> NodeBuilder {
        match self {
            Component::Arm => coop_arm_node::declare(b),
            Component::BaseCoordinator => coop_base_coordinator_node::declare(b),
            Component::ObjectTrajectory => coop_object_trajectory_node::declare(b),
            Component::SimBridge => coop_sim_bridge_node::declare(b),
            Component::InternalWrench => coop_internal_wrench_node::declare(b),
            Component::Supervisor => coop_supervisor_node::declare(b),
            Component::Markers => coop_markers_node::declare(b),
            Component::Recorder => coop_recorder::declarations()
                .into_iter()
                .fold(b, |b, p| b.declare(p)),
        }
    }

    /// Constructs the node (validates parameters, loads models) and returns its loop.
    pub fn instantiate(self, node: NodeHandle) -> Result<Runner, Failure> {
        Ok(match self {
            Component::Arm => Runner::Stepped(stepped(
                coop_arm_node::ArmNode::new(node).map_err(|e| fail!(e))?,
            )),
            Component::BaseCoordinator => Runner::Stepped(stepped(
                coop_base_coordinator_node::BaseCoordinatorNode::new(node).map_err(|e| fail!(e))?,
            )),
            Component::ObjectTrajectory => Runner::Stepped(stepped(
                coop_object_trajectory_node::ObjectTrajectoryNode::new(node)
                    .map_err(|e| fail!(e))?,
            )),
            Component::SimBridge => Runner::Stepped(stepped_with(
                coop_sim_bridge_node::SimBridge::new(node).map_err(|e| fail!(e))?,
                |n, error| {
                    let ended = error.map_or(Ok(()), Err);
                    n.finish(ended).map(|_summary| ()).map_err(|e| fail!(e))
                },
            )),
            Component::InternalWrench => Runner::Stepped(stepped_with(
                coop_internal_wrench_node::InternalWrenchNode::new(node).map_err(|e| fail!(e))?,
                |mut n, error| match error {
                    Some(e) => {
                        let _ = n.finish(); // the summary, whatever failed
                        Err(fail!(e))
                    }
                    None => n.finish().map_err(|e| fail!(e)),
                },
            )),
            Component::Supervisor => Runner::Stepped(stepped_with(
                coop_supervisor_node::Supervisor::new(node).map_err(|e| fail!(e))?,
                |mut n, error| {
                    let finished = n.finish().map_err(|e| fail!(e));
                    match error {
                        Some(e) => Err(fail!(e)),
                        None => finished,
                    }
                },
            )),
            Component::Markers => Runner::Stepped(stepped_with(
                coop_markers_node::MarkersNode::new(node).map_err(|e| fail!(e))?,
                |mut n, error| {
                    let finished = n.finish().map_err(|e| fail!(e));
                    match error {
                        Some(e) => Err(fail!(e)),
                        None => finished,
                    }
                },
            )),
            Component::Recorder => {
                let recorder_failure = |e: coop_recorder::RecorderError| Failure {
                    message: e.to_string(),
                    exit_code: e.exit_code() as u8,
                };
                let config = coop_recorder::RecorderConfig::from_params(node.params())
                    .map_err(recorder_failure)?;
                let logger = node.logger().clone();
                let log: coop_recorder::recorder::LogFn =
                    Arc::new(move |level: &str, msg: &str| {
                        let level = match level {
                            "WARN" => coop_runtime::LogLevel::Warn,
                            "ERROR" => coop_runtime::LogLevel::Error,
                            _ => coop_runtime::LogLevel::Info,
                        };
                        logger.log(level, file!(), line!(), msg);
                    });
                let rec = coop_recorder::ContainerRecorder::start(node.container(), config, log)
                    .map_err(recorder_failure)?;
                Runner::Passive(Box::new(move || {
                    rec.finish().map(|_summary| ()).map_err(recorder_failure)
                }))
            }
        })
    }

    /// Is it built before the container's other nodes (whatever its place on the command
    /// line)? The recorder: every publisher created after it gets its recording tap.
    pub fn builds_first(self) -> bool {
        matches!(self, Component::Recorder)
    }
}

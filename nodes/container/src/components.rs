//! The component kinds a container can run: each node crate's `declare` + `XNode::new` +
//! `run`, behind one type so the container treats them alike.

use coop_runtime::{NodeBuilder, NodeHandle};

/// Component kinds (the default node names of the node crates).
pub const KINDS: &[&str] = &[
    coop_arm_node::DEFAULT_NAME,
    coop_base_coordinator_node::DEFAULT_NAME,
    coop_object_trajectory_node::DEFAULT_NAME,
    coop_sim_bridge_node::DEFAULT_NAME,
    coop_internal_wrench_node::DEFAULT_NAME,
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

/// A built node, ready to run on its thread.
pub type Runner = Box<dyn FnOnce() -> Result<(), Failure> + Send>;

/// A component kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    Arm,
    BaseCoordinator,
    ObjectTrajectory,
    SimBridge,
    InternalWrench,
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
        }
    }

    /// The SCHED_FIFO priority of its thread on the 1 kHz path (None: normal priority).
    pub fn rt_priority(self) -> Option<i32> {
        use coop_runtime::realtime::priority;
        match self {
            Component::SimBridge => Some(priority::SIM),
            Component::Arm => Some(priority::CONTROL),
            // the desired twist of every step: on the 1 kHz path of every arm
            Component::BaseCoordinator | Component::ObjectTrajectory => {
                Some(priority::COORDINATION)
            }
            Component::InternalWrench => None,
        }
    }

    /// Declares the component's parameters.
    pub fn declare(self, b: NodeBuilder) -> NodeBuilder {
        match self {
            Component::Arm => coop_arm_node::declare(b),
            Component::BaseCoordinator => coop_base_coordinator_node::declare(b),
            Component::ObjectTrajectory => coop_object_trajectory_node::declare(b),
            Component::SimBridge => coop_sim_bridge_node::declare(b),
            Component::InternalWrench => coop_internal_wrench_node::declare(b),
        }
    }

    /// Constructs the node (validates parameters, loads models) and returns its loop.
    pub fn instantiate(self, node: NodeHandle) -> Result<Runner, Failure> {
        Ok(match self {
            Component::Arm => {
                let n = coop_arm_node::ArmNode::new(node).map_err(|e| fail!(e))?;
                Box::new(move || n.run().map_err(|e| fail!(e)))
            }
            Component::BaseCoordinator => {
                let n = coop_base_coordinator_node::BaseCoordinatorNode::new(node)
                    .map_err(|e| fail!(e))?;
                Box::new(move || n.run().map_err(|e| fail!(e)))
            }
            Component::ObjectTrajectory => {
                let n = coop_object_trajectory_node::ObjectTrajectoryNode::new(node)
                    .map_err(|e| fail!(e))?;
                Box::new(move || n.run().map_err(|e| fail!(e)))
            }
            Component::SimBridge => {
                let n = coop_sim_bridge_node::SimBridge::new(node).map_err(|e| fail!(e))?;
                Box::new(move || n.run().map(|_summary| ()).map_err(|e| fail!(e)))
            }
            Component::InternalWrench => {
                let n = coop_internal_wrench_node::InternalWrenchNode::new(node)
                    .map_err(|e| fail!(e))?;
                Box::new(move || n.run().map_err(|e| fail!(e)))
            }
        })
    }
}

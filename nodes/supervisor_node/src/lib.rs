//! # coop_supervisor_node: the team's supervisor (a component that runs in any container)
//!
//! It owns `/team/status` and `/team/resume`. The simulator is not the supervisor: replace the sim bridge by
//! real robots and this node still stops the team. It watches, from topics only:
//!
//! - every node's liveness ([`watchdog`]): each arm's `joint_reference`, each base coordinator's `cmd_vel`,
//!   the object trajectory's desired twist and the hardware's `/clock`; after RUNNING a source silent for
//!   `stale_stop_timeout` (wall; 0: realtime 0.3 s, lockstep 5 s, `coop_lockstep::liveness`) stops the team,
//!   naming the silent sources, longest silent first;
//! - the live internal wrench (24) of `/object/internal_wrench` ([`force_limit`]), from step 0: `|f_int|`
//!   above `internal_force_limit` or `|mu_int|` above `internal_torque_limit` at any arm stops the team;
//! - the start ([`start_gate`]): lockstep, RUNNING once every arm answered step 0 (the hardware waits at
//!   step 0 for it); realtime, once a settling window had every arm's references on time (refused with the
//!   measured share otherwise: STOPPED "refused to start ..."); in both, once the live internal wrench is
//!   heard (the force limit armed), or `node::INTERNAL_WRENCH_WAIT` later without it (logged);
//! - the task's end: STOPPED "duration reached" when the hardware's clock reaches `t_s + duration`.
//!
//! A stop is STOPPED with the reason and `arm_fault[]`; the others make the controlled stop (the object
//! trajectory decelerates, the coordinators ramp their cmd_vel down, the hardware holds once at rest); in
//! realtime the supervisor stands in for a silent coordinator whose platform still moves ([`stand_in`]:
//! its cmd_vel ramped down and its arms' compensation published as the coordinator would have, instead of
//! the platform running on to the hardware's command timeout). The
//! status is republished every 50 ms (`coop_lockstep::liveness::STATUS_PERIOD`): a silent supervisor stops
//! the team too (every coordinator's and the trajectory's fail safe). Only a std_msgs/String on
//! `/team/resume` resumes a fault stop, and only if every arm is heard again. `summary_file`: JSON at exit
//! (every status change, the fault with its detection times, the start gate's windows).

pub mod force_limit;
pub mod node;
pub mod parameters;
#[rustfmt::skip]
pub mod parameters_generated;
pub mod recorder_wait;
pub mod stand_in;
pub mod start_gate;
pub mod watchdog;

pub use node::Supervisor;
pub use parameters::declare;

/// Default node name.
pub const DEFAULT_NAME: &str = "supervisor";

/// Start-up or run-time failure of the node (exit code 2 for configuration errors, 1 otherwise).
pub use coop_runtime::NodeError;

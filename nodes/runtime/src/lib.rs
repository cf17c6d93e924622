//! coop_runtime: the ros2-client plumbing every node binary of the suite is built on.
//!
//! - [`RosArgs`]: the ROS 2 command line (`--ros-args -p/-r/--params-file/--log-level`).
//! - [`params`]: typed declarations with descriptors and ranges, ROS 2 YAML files,
//!   rcl precedence, validation, rcl_interfaces parameter services, lock-free reads.
//! - [`Container`]: one DDS participant per process (domain from `ROS_DOMAIN_ID`,
//!   loopback discovery on `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`), many
//!   [`NodeHandle`]s on it, in-memory delivery between them, DDS for everyone else.
//! - [`Publisher`]/[`Subscription`] with explicit [`qos`] presets; a subscription is a
//!   channel a loop can `select!` on with other inputs and a timeout. [`Batch`]: a step's
//!   publishes reach each in-memory subscriber node together (one wake-up, not one per
//!   message); [`WaitSet`]: sleep until every input of a step arrived (woken once, by the last).
//! - [`loan`]: loaned messages ([`Publisher::loan`], [`Subscription::recycle`]): a topic's
//!   pool of messages reused in place, so steady in-container streams allocate nothing.
//! - [`Clock`] (wall or /clock sim time), [`Logger`] (/rosout + stderr, throttled),
//!   [`Shutdown`] (SIGINT/SIGTERM).
//! - [`executor`]: nodes as non-blocking turns ([`Spin`]), [`spin_alone`] (a node on its own
//!   thread) and [`Executor`] (all nodes of a container on one thread, woken by a [`Notify`]).
//! - [`link_faults`]: loss, delay, jitter and reordering on chosen topics where they cross
//!   DDS (`COOP_LINK_FAULTS`), for fault experiments.
//! - [`record_tap`]: what a recorder running inside the container takes from its publishers
//!   (in memory, counted, lossless in lockstep).
//! - [`published`]: what each topic's publishers published, written at close
//!   (`COOP_PUBLISHED_REPORT`), so a recorder over DDS counts what its bag lacks exactly.
//! - [`services`]: `std_srvs/srv/Trigger` servers of a node ([`NodeHandle::trigger_service`]).
//!
//! ```no_run
//! use coop_msgs::geometry_msgs::WrenchStamped as Wrench;
//! use coop_runtime::{params::Param, qos, Container, RuntimeError};
//! fn run() -> Result<(), RuntimeError> {
//!     let c = Container::from_env()?;
//!     let node = c
//!         .node("arm")
//!         .declare(Param::f64("stiffness", 200.0).range(0.0, 1e4, 0.0).description("K [N/m]"))
//!         .build()?;
//!     let k = node.param::<f64>("stiffness")?;
//!     let input = node.subscription::<Wrench>("wrench", qos::sensor_data())?;
//!     let output = node.publisher::<Wrench>("wrench_out", qos::reliable_state())?;
//!     let stop = node.shutdown().clone();
//!     loop {
//!         coop_runtime::select! {
//!             recv(stop.receiver()) -> _ => break,
//!             recv(input.receiver()) -> m => { let _gain = k.get(); output.publish(m.unwrap())?; }
//!             default(std::time::Duration::from_millis(100)) => {}
//!         }
//!     }
//!     c.close(std::time::Duration::from_millis(200));
//!     Ok(())
//! }
//! ```

pub mod args;
pub mod binary;
pub mod builtin_msgs;
pub mod clock;
pub mod container;
pub mod cpu_time;
pub mod errors;
pub mod executor;
pub mod link_faults;
pub mod loan;
pub mod logging;
pub mod message;
pub mod names;
pub mod node;
pub mod params;
pub mod published;
pub mod pubsub;
pub mod qos;
pub mod realtime;
pub mod record_tap;
pub mod services;
pub mod shutdown;

mod param_services;
mod pump;

pub use args::{LogLevel, RosArgs};
pub use binary::ExitStatus;
pub use clock::Clock;
pub use container::{Container, ContainerOptions};
pub use crossbeam_channel::{never, select, Receiver};
pub use errors::{ArgsError, NameError, NodeError, ParamError, RuntimeError};
pub use executor::{spin_alone, Executor, Notify, Spin, Turn};
pub use logging::Logger;
pub use message::Message;
pub use node::{NodeBuilder, NodeHandle};
pub use pubsub::{Batch, Publisher, Subscription, WaitSet};
pub use shutdown::Shutdown;

//! coop_recorder: a ROS 2 recorder node writing rosbag2 bag folders with MCAP storage, as
//! `ros2 bag record -s mcap` does (profile `ros2`, `ros2msg` schemas, `cdr` messages,
//! per-channel `offered_qos_profiles`, zstd chunks, summary, `metadata.yaml`).
//!
//! - [`config`]: ROS parameters (`output`, `topics`, `all`, `regex`, `exclude`, ...) and the
//!   short command line `recorder_node -o DIR [-a] [-e REGEX] [TOPIC...]`.
//! - [`discovery`]: DDS names to ROS names, offered QoS of discovered writers (rosbag2's
//!   spelling), the reader QoS that matches them (reliable/transient-local only when every
//!   publisher offers it).
//! - [`raw`]: a rustdds deserializer adapter that keeps the serialized bytes: messages are
//!   stored exactly as received, never re-serialised.
//! - [`definitions`]: schema texts from coop_msgs, or from `.msg` files under `msg_paths`.
//! - [`component`]: the recorder inside a container: every topic its publishers publish, in
//!   memory from the container's recording tap, counted, lossless in lockstep.
//! - [`recorder`]: the poll/discovery loop and the writer thread (the DDS side never waits on
//!   the disk).
//! - [`status`]: `<node>/status`, what the bag holds of each topic (a lockstep team's supervisor
//!   can wait for it before the hardware leaves step 0).
//!
//! Topics of types neither coop_msgs nor `msg_paths` define are reported and skipped.

#[rustfmt::skip]
pub mod parameters_generated;
pub mod component;
pub mod config;
pub mod definitions;
pub mod discovery;
pub mod errors;
pub mod node;
pub mod raw;
pub mod recorder;
pub mod status;
pub mod summary;

pub use component::ContainerRecorder;
pub use config::{declarations, RecorderConfig, Selection, DEFAULT_NAME};
pub use errors::RecorderError;
pub use recorder::{RecordSummary, Recorder};

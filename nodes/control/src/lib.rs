//! # coop_control
//!
//! The control laws of "An impedance-based control architecture for multi-robot cooperative dual-arm
//! mobile manipulation" (equations (4)-(34)) as a pure Rust crate: no ROS, fixed-size nalgebra types,
//! nothing on the per-cycle path allocates. Each concept is one module; every public function carries
//! the paper's name and equation number.
//!
//! ## Conventions (derived in the module docs, summarised here)
//! - Twists and wrenches are `(linear; angular)` (eq. 1).
//! - The estimated grasp orientation `eta_i` is the orientation of the end-effector (grasp) frame
//!   `Sigma_i` expressed in the object frame `Sigma_o` (`R_oi`, maps `Sigma_i` coordinates to
//!   `Sigma_o` coordinates). The paper's `R(eta)` "transformation from `Sigma_o` to `Sigma_i`" is
//!   therefore `R_oi^T`; see [`grasp`].
//! - `G_i(rho) = [I 0; S(rho) I]` (4) maps a wrench at the grasp point to the object centre of mass;
//!   `G_i^T` maps the object twist to the grasp-point twist (`v + omega x rho`).
//! - Wrench sign: the arm uses the wrench the object exerts **on the end effector** (what a wrist
//!   sensor reports as load); the impedance (28) yields in the direction of that wrench. See [`object`].
//! - Arm quantities (poses, twists, Jacobians, impedance) are expressed in the arm base frame (the
//!   root of the arm model), twists referenced at the end-effector origin (Pinocchio
//!   `LOCAL_WORLD_ALIGNED`).
//! - Orientation errors and deflections are rotation vectors (`log` of a rotation), never Euler angles.
//! - The team maths (23)-(26) (grasp matrix, no-squeeze inverse, internal / external split, weighted
//!   inverses, sensor -> object map) for any number of arms lives in [`team`] (slices, a
//!   Model/Data pair); [`object::GraspMatrix`] and [`load_distribution`] are fixed-size views of it.

//!
//! ## Beyond the paper (issue 9; each off unless the arm node enables it)
//! - [`load_distribution`]: weighted pseudo-inverses of `G` (capacity shares, stiffness metric) and the
//!   internal target of a load distribution;
//! - [`internal_force_feedback`]: integral action on the internal wrench in the stiffness metric (an
//!   external push is not corrected);
//! - [`grasp_estimation`]: online gradient estimate of `eta_i`, `rho_i` from the commanded velocity and
//!   the internal wrench (dead zone, cone/ball projection, convergence flag, reference arm);
//! - [`object_impedance`]: the user's object impedance (27) -> block-diagonal arm impedances (28),
//!   refused below the grasp spread.
//!
//! ## For real sensors
//! - [`tare`]: the wrist sensor's offset, measured against the arm's expected reading and blended in.

// Index loops over joints/arms mirror the equations; iterator chains would obscure them.
#![allow(clippy::needless_range_loop)]

pub mod arm_step;
pub mod base;
pub mod clik;
pub mod controlled_stop;
pub mod errors;
pub mod grasp;
pub mod grasp_estimation;
pub mod impedance;
pub mod internal;
pub mod internal_force_feedback;
pub mod kinematics;
pub mod load_distribution;
pub mod object;
pub mod object_impedance;
pub mod so3;
pub mod tare;
pub mod team;
pub mod trajectory;
pub mod tuning;

pub use errors::ControlError;

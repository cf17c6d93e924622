//! # coop_model: robot model and rigid-body dynamics from URDF
//!
//! A fixed-base kinematic tree of revolute/prismatic joints is read from URDF ([`Model`]); fixed joints
//! become frames. The algorithms follow R. Featherstone, *Rigid Body Dynamics Algorithms* (Springer 2008)
//! and use Pinocchio's split between the immutable [`Model`] and a preallocated workspace [`Data`]:
//! `algorithm(&model, &mut data, q, ...)`. No algorithm allocates; all spatial algebra uses fixed-size
//! nalgebra types ([`spatial`]). Spatial vectors are (linear; angular).
//!
//! | function | what | reference |
//! | --- | --- | --- |
//! | [`forward_kinematics`], [`frame_placement`] | joint and frame placements | ch. 4 |
//! | [`frame_jacobian`] | 6 x nv Jacobian, base-aligned at the frame origin | ch. 4.2 |
//! | [`rnea()`] | inverse dynamics `tau = M a + C v + g` | ch. 5.3 |
//! | [`crba()`] | mass matrix `M(q)` | ch. 6.2 |
//! | [`aba()`] | forward dynamics `ddq` | ch. 7.3 |
//! | [`gravity_torque`], [`nonlinear_effects`] | `g(q)`, `C(q, v) v + g(q)` | ch. 5.3 |
//!
//! Conventions: the model's world frame is the URDF root link (or the `root_link` of
//! [`Model::from_urdf_chain`]); gravity defaults to (0, 0, -9.81) in the URDF root frame (a chain gets it
//! rotated into its root frame). Joint order: parents before children, branches in URDF file order; use
//! [`Model::joint_names`]. URDF `continuous` joints are revolute joints without limits and one
//! coordinate (nq == nv, unlike Pinocchio's (cos, sin) pair). Every URDF link is a frame
//! ([`Model::frame_id`]); fixed joints are folded into frames and their links' inertias into the
//! carrying body. Floating, planar, spherical and mimic joints are rejected.
//!
//! ```
//! use coop_model::{Model, Data, rnea, frame_jacobian};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/lwr4plus.urdf");
//! let model = Model::from_urdf_file(path).unwrap();
//! let mut data = Data::new(&model);
//! let q = [0.1; 7];
//! let tau = rnea(&model, &mut data, &q, &[0.0; 7], &[0.0; 7]).clone();
//! let ee = model.frame_id("lwr_ee").unwrap();
//! let mut j = nalgebra::DMatrix::zeros(6, model.nv());
//! frame_jacobian(&model, &mut data, &q, ee, &mut j);
//! assert_eq!(tau.len(), 7);
//! ```

pub mod aba;
pub mod crba;
pub mod data;
mod diagnose;
pub mod errors;
pub mod gravity;
pub mod jacobian;
pub mod joint;
pub mod kinematics;
pub mod model;
pub mod nonlinear;
pub mod rnea;
pub mod spatial;
mod urdf;

pub use aba::aba;
pub use crba::crba;
pub use data::Data;
pub use errors::ModelError;
pub use gravity::gravity_torque;
pub use jacobian::frame_jacobian;
pub use joint::{Joint, JointKind};
pub use kinematics::{forward_kinematics, frame_placement};
pub use model::{Frame, FrameId, Model};
pub use nonlinear::nonlinear_effects;
pub use rnea::rnea;
pub use spatial::{Force, Inertia, Motion, Se3};

//! Shared test support.
pub mod team;

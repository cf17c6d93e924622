//! Temporary private copy of the executor contract of `coop_runtime::executor` (briefs/s3/exec-a.md),
//! exactly as specified there, until the runtime's lands; then this module re-exports the runtime's.

use std::time::Instant;

/// What a node's turn did (rclcpp: one spin_some of one node).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// It did work (handled a message, computed, published): poll every node again before sleeping.
    Busy,
    /// Nothing to do until a message reaches one of its subscriptions or `until` passes (None: messages only).
    Idle { until: Option<Instant> },
    /// Its loop has ended normally (duration reached, its own stop condition).
    Done,
}

/// A node as a sequence of non-blocking turns.
pub trait Spin {
    type Error;
    /// Handles what is queued and what is due at `now`; never blocks, never sleeps.
    fn spin_once(&mut self, now: Instant) -> Result<Turn, Self::Error>;
}

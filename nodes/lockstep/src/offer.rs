//! What [`crate::StepRing::offer`] did with an input (protocol: "Past, duplicate and future messages").

/// The outcome of offering the input of a step to a ring while its consumer waits for step `w`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offer {
    /// Stored for its step (`w <= k < w + depth`).
    Stored,
    /// Older than the step being waited for (`k < w`): dropped.
    Past,
    /// Too far ahead for the ring (`k >= w + depth`): dropped (counted as "future step").
    TooFar,
    /// The same step offered again: the newer one replaced it (an idempotent resend).
    Replaced,
}

//! Test helpers shared by the suite's crates (dev-dependency only).

pub mod alloc;

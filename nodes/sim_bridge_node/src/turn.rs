//! The executor contract the bridge implements: `coop_runtime::executor`'s `Spin` and `Turn`
//! (the container's one-thread executor steps it; `run` spins it alone on its own thread).

pub use coop_runtime::executor::{Spin, Turn};

//! coop_runtime: see README.

//! coop_world: see README.

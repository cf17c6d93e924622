//! coop_model: see README.

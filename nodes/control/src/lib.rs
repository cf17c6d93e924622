//! coop_control: see README.

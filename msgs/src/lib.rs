//! coop_msgs: see README.

//! coop_analysis: offline analysis of recorded runs.

//! Markdown for one run and the combined `report.md` / `report.json` that put our numbers next
//! to the paper's (section IV-B). Every verdict is computed from the run JSON, none is written in.
//!
//! | file | holds |
//! | --- | --- |
//! | `mod.rs` | the paper's numbers (section IV-B) |
//! | `format.rs` | number formatting of the tables (`n/a` when not finite) |
//! | `run_section.rs` | the Markdown section of one run and its recording's completeness |
//! | `comparisons.rs` | the paper's claims next to our numbers, per run |
//! | `runs.rs` | reading the run JSON of the analysed folders |
//! | `profiles.rs` | the "Profiles" section: sigma(f1), sigma(f4) of each profile's unbiased run |
//! | `profiles_figure.rs` | the profiles figure, ideal against hardware |
//! | `combined.rs` | the combined report of several runs |

mod combined;
mod comparisons;
mod format;
mod profiles;
mod profiles_figure;
mod run_section;
mod runs;

pub use combined::combine;
pub(crate) use comparisons::arms_1_and_4;
pub use comparisons::comparisons;
pub(crate) use format::fmt_num;
pub use profiles::{profile_summaries, profiles_markdown};
pub use profiles_figure::{draw_profiles_figure, ProfilesFigure, PROFILES_FIGURE};
pub use run_section::{completeness_markdown, run_markdown};
pub use runs::read_runs;

/// The paper's numbers (section IV-B).
pub mod paper {
    pub const SIGMA_F1: f64 = 2.16;
    pub const SIGMA_F4: f64 = 1.34;
    pub const PEAK_TIMES: [f64; 2] = [15.0, 36.0];
    pub const EE4_UPPER_X_DRIFT: f64 = 0.02;
}

#[cfg(test)]
pub(crate) mod tests;

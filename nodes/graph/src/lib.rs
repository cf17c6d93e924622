//! The suite's topic graph, frames and message types: the one source of truth.
//!
//! Nodes build their topic names with the functions here, the README's topic table is
//! generated from [`TOPICS`] (`coop-graph topics`) and a test checks that the README
//! holds exactly that table. Message type names are checked against the `coop_msgs`
//! types in the integration tests of the node crates.

pub mod frames;
pub mod recorder_status;
pub mod topics;

pub use topics::{Qos, TopicSpec, TOPICS};

/// Renders a markdown table (header row, separator, rows).
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    out.push_str(&format!("| {} |\n", header.join(" | ")));
    out.push_str(&format!(
        "|{}\n",
        header.iter().map(|_| " --- |").collect::<String>()
    ));
    for r in rows {
        out.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    out
}

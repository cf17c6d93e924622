//! The markers node's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/markers_node/parameters.yaml` ([`crate::parameters_generated`]); the rules the schema cannot
//! write are the validator below. The node takes the team's parameter file: its wildcard section's
//! parameters of other nodes (`mode`, `ts`) are skipped, `use_sim_time` is read.

use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;

pub use crate::parameters_generated::Params;

fn validate(v: &ParamView) -> Result<(), String> {
    let p = Params::from_view(v)?;
    let size = &p.object.size;
    if size.len() != 2 || !size.iter().all(|x| x.is_finite() && *x > 0.0) {
        return Err(format!(
            "object.size must be 2 finite values > 0 (x, y), got {size:?}"
        ));
    }
    Ok(())
}

/// Declares every parameter of the markers node, and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b)
        .validator(validate)
        .skip_unknown_in_wildcard(true)
}

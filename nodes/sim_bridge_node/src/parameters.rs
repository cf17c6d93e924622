//! The sim bridge's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/sim_bridge_node/parameters.yaml` ([`crate::parameters_generated`]); the cross-parameter rules
//! are the validator below.

use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;

pub use crate::parameters_generated::Params;

fn validate(v: &ParamView) -> Result<(), String> {
    // `mode` is the schema's one_of<>: the runtime refuses another value before this runs
    let p = Params::from_view(v)?;
    if p.team.arms.is_empty() {
        return Err("team.arms must name at least one arm".into());
    }
    crate::spike::WrenchSpike::from_params(&p)?;
    Ok(())
}

/// Declares every parameter of the sim bridge, and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b).validator(validate)
}

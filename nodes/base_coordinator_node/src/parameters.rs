//! The coordinator's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/base_coordinator_node/parameters.yaml` ([`crate::parameters_generated`]); the cross-parameter
//! rules are the validator below.

use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;

pub use crate::parameters_generated::Params;

fn check(v: &ParamView<'_>) -> Result<(), String> {
    // `mode` is the schema's one_of<>: the runtime refuses another value before this runs
    let p = Params::from_view(v)?;
    let a = &p.arms;
    if !(a.len() == 2 && a.iter().all(|s| !s.is_empty()) && a[0] != a[1]) {
        return Err(format!(
            "arms must name two different arm namespaces [left, right], got {a:?}"
        ));
    }
    for (n, x) in [
        ("c_x", p.c_x),
        ("c_y", p.c_y),
        ("c_phi", p.c_phi),
        ("d_x", p.d_x),
        ("d_y", p.d_y),
        ("d_phi", p.d_phi),
        ("max_linear_speed", p.max_linear_speed),
        ("max_angular_speed", p.max_angular_speed),
    ] {
        if !x.is_finite() {
            return Err(format!("{n} must be finite, got {x}"));
        }
    }
    Ok(())
}

/// Declares every parameter and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b).validator(check)
}

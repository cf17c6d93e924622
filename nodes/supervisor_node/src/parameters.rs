//! The supervisor's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/supervisor_node/parameters.yaml` ([`crate::parameters_generated`]); the cross-parameter rules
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
    Ok(())
}

/// Declares every parameter of the supervisor, and the validator.
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b).validator(validate)
}

#[cfg(test)]
mod tests {
    use super::Params;
    use coop_control::controlled_stop::{
        DEFAULT_ANGULAR_DECELERATION, DEFAULT_LINEAR_DECELERATION,
    };

    /// The stand-in ramps a silent coordinator's platform down as the coordinator would have: the
    /// schema's stop bounds are the library's defaults, the coordinators' (checked, not copied).
    #[test]
    fn the_stand_in_decelerates_within_the_coordinators_stop_bounds() {
        let p = Params::default();
        assert_eq!(
            [p.stop.linear_deceleration, p.stop.angular_deceleration],
            [DEFAULT_LINEAR_DECELERATION, DEFAULT_ANGULAR_DECELERATION]
        );
    }
}

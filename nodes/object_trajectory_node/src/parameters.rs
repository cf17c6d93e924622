//! The node's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/object_trajectory_node/parameters.yaml` ([`crate::parameters_generated`]); the validator
//! builds the whole trajectory to check a change.

use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;

pub use crate::parameters_generated::Params;
use crate::trajectory_params::build_trajectory;

fn check(v: &ParamView<'_>) -> Result<(), String> {
    // `mode` is the schema's one_of<>: the runtime refuses another value before this runs
    let p = Params::from_view(v)?;
    build_trajectory(&p).map(|_| ())
}

/// Declares every parameter and the validator (the whole trajectory is built to check a change).
pub fn declare(b: NodeBuilder) -> NodeBuilder {
    crate::parameters_generated::declare_parameters(b).validator(check)
}

#[cfg(test)]
mod tests {
    use coop_control::controlled_stop::{
        DEFAULT_ANGULAR_DECELERATION, DEFAULT_LINEAR_DECELERATION,
    };

    /// The schema's stop bounds are the controlled stop's, as the library writes them.
    #[test]
    fn schema_stop_bounds_are_the_library_defaults() {
        let p = super::Params::default();
        assert_eq!(
            [p.stop.linear_deceleration, p.stop.angular_deceleration],
            [DEFAULT_LINEAR_DECELERATION, DEFAULT_ANGULAR_DECELERATION]
        );
    }
}

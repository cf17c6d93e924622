//! The markers node's parameters: the declarations and the typed [`Params`] come from its schema
//! `nodes/markers_node/parameters.yaml` ([`crate::parameters_generated`]); the rules the schema cannot
//! write are the validator below. The node takes the team's parameter file: its wildcard section's
//! parameters of other nodes (`mode`, `ts`) are skipped, `use_sim_time` is read.

use coop_runtime::params::ParamView;
use coop_runtime::NodeBuilder;

use crate::markers::Style;
pub use crate::parameters_generated::Params;

impl From<&Params> for Style {
    /// The drawing's sizes and scales from the parameters (`object.size` validated: two values).
    fn from(p: &Params) -> Style {
        Style {
            object_size: [p.object.size[0], p.object.size[1]],
            line_width: p.line_width,
            force_scale: p.force_scale,
            force_color_max: p.force_color_max,
            shaft_diameter: p.arrow.shaft_diameter,
            head_diameter: p.arrow.head_diameter,
            head_length: p.arrow.head_length,
            status_height: p.status.height,
            status_offset: p.status.offset,
        }
    }
}

impl Default for Style {
    /// The schema's defaults (its one home: `nodes/markers_node/parameters.yaml`).
    fn default() -> Style {
        Style::from(&Params::default())
    }
}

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

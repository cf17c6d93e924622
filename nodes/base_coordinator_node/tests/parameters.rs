//! The coordinator's schema defaults are the library's: the paper's potential (31)-(33) and the
//! controlled stop's bounds (checked, not copied: the schema is where the node's defaults are written).

use coop_base_coordinator_node::parameters::Params;
use coop_control::base::BasePotential;
use coop_control::controlled_stop::{DEFAULT_ANGULAR_DECELERATION, DEFAULT_LINEAR_DECELERATION};

#[test]
fn schema_defaults_are_the_paper_potential_and_the_stop_bounds() {
    let p = Params::default();
    let b = BasePotential::paper();
    assert_eq!(
        [p.c_x, p.c_y, p.c_phi, p.d_x, p.d_y, p.d_phi],
        [b.c_x, b.c_y, b.c_phi, b.d_x, b.d_y, b.d_phi]
    );
    assert_eq!(
        [p.max_linear_speed, p.max_angular_speed],
        [b.max_linear, b.max_angular]
    );
    assert_eq!(
        [p.stop.linear_deceleration, p.stop.angular_deceleration],
        [DEFAULT_LINEAR_DECELERATION, DEFAULT_ANGULAR_DECELERATION]
    );
}

//! # coop_scenarios: the issue 9 scenarios' numbers, from the recorded bag
//!
//! A scenario run is the real node suite (team.sh) recorded by recorder_node. [`Run::read`] takes from
//! the bag `/object/internal_wrench` (f_int per arm (24), computed by internal_wrench_node with the TRUE
//! grasps, so it is the stress the object really feels), `/object/pose` vs `/object/desired_pose` (path
//! error) and `/{arm}/grasp_estimate` (the online estimates); [`summarize`] turns them into the numbers
//! issue 9 asks for; [`report`] puts the off/on variants of each scenario beside the targets.
//! Internal forces are smoothed by the paper's 300 ms moving average before peaks and deviations.
//!
//! | module | what |
//! | --- | --- |
//! | [`run`] | the scenario topics of a recorded bag |
//! | [`truth`] | the true grasps (world file) and the sim bridge's object trace |
//! | [`signals`] | moving average, vector std, settling time |
//! | [`summary`] | the numbers of one run |
//! | [`report`] | off/on beside the targets, markdown |
//! | [`figures`] | the figure of one scenario |

pub mod error;
pub mod figures;
pub mod report;
pub mod run;
pub mod signals;
pub mod summary;
pub mod truth;

pub use error::ScenarioError;
pub use report::{
    markdown, report_lines, Line, IMPEDANCE_SCENARIO_K_RZ, IMPEDANCE_SCENARIO_K_T, PUSH_FORCE,
    PUSH_TORQUE,
};
pub use run::{ArmSamples, Estimate, Run};
pub use signals::{moving_average, settling_time, vector_std};
pub use summary::{summarize, ArmForces, EstimateSummary, Summary};
pub use truth::{read_object_trace, true_grasps, TrueGrasps};

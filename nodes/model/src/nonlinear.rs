//! Nonlinear effects `C(q, v) v + g(q)`: RNEA with a = 0 (Featherstone ch. 5.3).

use crate::data::Data;
use crate::kinematics::check_len;
use crate::model::Model;
use crate::rnea::rnea_impl;
use nalgebra::DVector;

/// Coriolis, centrifugal and gravity torques `C(q, v) v + g(q)` (result in `data.tau`).
pub fn nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> &'a DVector<f64> {
    check_len(model, "v", v);
    rnea_impl(model, data, q, Some(v), None);
    &data.tau
}

//! Generalised gravity `g(q)`: RNEA with v = a = 0 (Featherstone ch. 5.3).

use crate::data::Data;
use crate::model::Model;
use crate::rnea::rnea_impl;
use nalgebra::DVector;

/// Joint torques that hold the robot still against gravity, `g(q)` (result in `data.tau`).
pub fn gravity_torque<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVector<f64> {
    rnea_impl(model, data, q, None, None);
    &data.tau
}

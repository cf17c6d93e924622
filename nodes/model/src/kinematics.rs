//! Forward kinematics (Featherstone ch. 4.1-4.2): joint placements `parent_M_i(q)` and `world_M_i(q)`.

use crate::data::Data;
use crate::model::{FrameId, Model};
use nalgebra::Isometry3;

#[inline(always)]
pub(crate) fn check_len(model: &Model, name: &str, x: &[f64]) {
    assert!(
        x.len() == model.nv(),
        "coop_model: `{name}` has length {} but the model has nv = {}",
        x.len(),
        model.nv()
    );
}

/// Compute `data.li_m_i` and `data.o_m_i` (placements of every body in its parent and in the base frame).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    check_len(model, "q", q);
    for (i, j) in model.joints.iter().enumerate() {
        let li = j.parent_to_child(q[i]);
        data.li_m_i[i] = li;
        data.o_m_i[i] = match j.parent {
            Some(p) => data.o_m_i[p].compose(&li),
            None => li,
        };
    }
}

/// Placement of a frame in the base frame, from the joint placements of the last
/// [`forward_kinematics`] (also filled by [`crate::frame_jacobian`], [`crate::crba()`], [`crate::rnea()`], [`crate::aba()`]).
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Isometry3<f64> {
    frame_se3(model, data, frame).to_isometry()
}

#[inline(always)]
pub(crate) fn frame_se3(model: &Model, data: &Data, frame: FrameId) -> crate::spatial::Se3 {
    let f = &model.frames[frame];
    match f.parent {
        Some(p) => data.o_m_i[p].compose(&f.placement),
        None => f.placement,
    }
}

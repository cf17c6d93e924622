//! Frame Jacobian (Featherstone ch. 4.2 / Pinocchio `computeFrameJacobian` with `LOCAL_WORLD_ALIGNED`).

use crate::data::Data;
use crate::joint::JointKind;
use crate::kinematics::{forward_kinematics, frame_se3};
use crate::model::{FrameId, Model};
use nalgebra::DMatrix;

/// 6 x nv Jacobian of a frame, rows (linear; angular), in the base-aligned frame at the frame's origin:
/// `[v_origin; omega] = J qdot`, both expressed in base coordinates (Pinocchio `LOCAL_WORLD_ALIGNED`).
/// Computes forward kinematics itself. `out` must be 6 x nv; columns of joints that do not move the frame are 0.
pub fn frame_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    out: &mut DMatrix<f64>,
) {
    assert!(
        out.nrows() == 6 && out.ncols() == model.nv(),
        "coop_model: frame_jacobian output is {}x{}, expected 6x{}",
        out.nrows(),
        out.ncols(),
        model.nv()
    );
    forward_kinematics(model, data, q);
    out.fill(0.0);
    let p_f = frame_se3(model, data, frame).trans;
    let mut k = model.frames[frame].parent;
    while let Some(j) = k {
        let joint = &model.joints[j];
        let m = &data.o_m_i[j];
        let axis = m.rot * joint.axis;
        let lin = match joint.kind {
            JointKind::Revolute => axis.cross(&(p_f - m.trans)),
            JointKind::Prismatic => axis,
        };
        let mut col = out.column_mut(j);
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        if joint.kind == JointKind::Revolute {
            col[3] = axis.x;
            col[4] = axis.y;
            col[5] = axis.z;
        }
        k = joint.parent;
    }
}

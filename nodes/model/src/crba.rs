//! Composite-rigid-body algorithm for the joint-space mass matrix (Featherstone ch. 6.2, table 6.2),
//! with composite inertias and motion subspaces expressed in the base frame (as Pinocchio does), so that
//! each entry `M[j, i] = S_j . (Ic_i S_i)` is a 6-dot product.

use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// Full symmetric mass matrix `M(q)` (in `data.m`). Also fills `data.li_m_i` and `data.o_m_i`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DMatrix<f64> {
    crate::kinematics::check_len(model, "q", q);
    for (i, j) in model.joints.iter().enumerate() {
        let li = j.parent_to_child(q[i]);
        data.li_m_i[i] = li;
        let m = match j.parent {
            Some(p) => data.o_m_i[p].compose(&li),
            None => li,
        };
        data.o_m_i[i] = m;
        let m = &m;
        data.o_ycrb[i] = model.inertias[i].transformed(m);
        data.o_s[i] = m.act_motion(&j.motion_subspace());
    }
    data.m.fill(0.0);
    let n = model.joints.len();
    let m = data.m.as_mut_slice(); // column-major n x n
    for i in (0..n).rev() {
        let f = data.o_ycrb[i].mul_motion(&data.o_s[i]);
        let mut k = Some(i);
        while let Some(j) = k {
            let mij = data.o_s[j].dot(&f);
            m[i * n + j] = mij;
            m[j * n + i] = mij;
            k = model.parents[j];
        }
        if let Some(p) = model.parents[i] {
            data.o_ycrb[p] = data.o_ycrb[p].add(&data.o_ycrb[i]);
        }
    }
    &data.m
}

//! Articulated-body algorithm for forward dynamics (Featherstone ch. 7.3, table 7.1), in body coordinates.

use crate::data::Data;
use crate::kinematics::check_len;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use nalgebra::{DVector, Vector3};

/// Joint accelerations `ddq = M(q)^-1 (tau - C(q, v) v - g(q))` (in `data.ddq`), in O(n).
/// Also fills `data.li_m_i`, `data.o_m_i`, `data.v`, `data.a`.
/// Needs M(q) positive definite: a joint that moves no mass or inertia about its axis gives non-finite output.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> &'a DVector<f64> {
    check_len(model, "q", q);
    check_len(model, "v", v);
    check_len(model, "tau", tau);
    let n = model.joints.len();
    // Pass 1: velocities, velocity-product accelerations, body inertias and bias forces.
    for (i, j) in model.joints.iter().enumerate() {
        let li = j.parent_to_child(q[i]);
        data.li_m_i[i] = li;
        let sq = j.motion_subspace().scale(v[i]);
        let vi = match j.parent {
            Some(p) => {
                data.o_m_i[i] = data.o_m_i[p].compose(&li);
                li.act_inv_motion(&data.v[p]).add(&sq)
            }
            None => {
                data.o_m_i[i] = li;
                sq
            }
        };
        data.v[i] = vi;
        data.c[i] = vi.cross_motion(&sq);
        let inertia = &model.inertias[i];
        data.ia[i] = inertia.to_matrix();
        data.pa[i] = vi.cross_force(&inertia.mul_motion(&vi)).to_vector();
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let s = j.motion_subspace().to_vector();
        let u = data.ia[i] * s;
        let d = s.dot(&u);
        let uu = tau[i] - s.dot(&data.pa[i]);
        data.u[i] = u;
        data.d[i] = d;
        data.uu[i] = uu;
        if let Some(p) = j.parent {
            let dinv = 1.0 / d;
            let ia = data.ia[i] - u * (u.transpose() * dinv);
            let pa = data.pa[i] + ia * data.c[i].to_vector() + u * (uu * dinv);
            let li = &data.li_m_i[i];
            data.ia[p] += li.transform_inertia_matrix(&ia);
            let fp = li.act_force(&Force::from_vector(&pa));
            data.pa[p] += fp.to_vector();
        }
    }
    // Pass 3: accelerations, root to leaves.
    let a0 = Motion {
        lin: -model.gravity,
        ang: Vector3::zeros(),
    };
    for (i, j) in model.joints.iter().enumerate() {
        let li = &data.li_m_i[i];
        let a_p = match j.parent {
            Some(p) => li.act_inv_motion(&data.a[p]),
            None => li.act_inv_motion(&a0),
        };
        let ai = a_p.add(&data.c[i]);
        let qdd = (data.uu[i] - data.u[i].dot(&ai.to_vector())) / data.d[i];
        data.ddq[i] = qdd;
        data.a[i] = ai.add(&j.motion_subspace().scale(qdd));
    }
    &data.ddq
}

//! Recursive Newton-Euler inverse dynamics (Featherstone ch. 5.3, table 5.1), in body coordinates.

use crate::data::Data;
use crate::kinematics::check_len;
use crate::model::Model;
use crate::spatial::Motion;
use nalgebra::DVector;

/// `tau = M(q) a + C(q, v) v + g(q)` by RNEA. Gravity enters as a base acceleration `-g`.
/// Also fills `data.li_m_i`, `data.o_m_i`, `data.v`, `data.a`, `data.f`.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> &'a DVector<f64> {
    check_len(model, "v", v);
    check_len(model, "a", a);
    rnea_impl(model, data, q, Some(v), Some(a));
    &data.tau
}

/// RNEA with optional velocity / acceleration (None = zeros, skipped).
pub(crate) fn rnea_impl(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
) {
    check_len(model, "q", q);
    let a0 = Motion {
        lin: -model.gravity,
        ang: nalgebra::Vector3::zeros(),
    };
    for (i, j) in model.joints.iter().enumerate() {
        let li = j.parent_to_child(q[i]);
        data.li_m_i[i] = li;
        let s = j.motion_subspace();
        let (v_p, a_p) = match j.parent {
            Some(p) => {
                data.o_m_i[i] = data.o_m_i[p].compose(&li);
                (li.act_inv_motion(&data.v[p]), li.act_inv_motion(&data.a[p]))
            }
            None => {
                data.o_m_i[i] = li;
                (Motion::zero(), li.act_inv_motion(&a0))
            }
        };
        let mut vi = v_p;
        let mut ai = a_p;
        if let Some(v) = v {
            let sq = s.scale(v[i]);
            vi = vi.add(&sq);
            ai = ai.add(&vi.cross_motion(&sq));
        }
        if let Some(a) = a {
            ai = ai.add(&s.scale(a[i]));
        }
        let inertia = &model.inertias[i];
        let mut f = inertia.mul_motion(&ai);
        if v.is_some() {
            f = f.add(&vi.cross_force(&inertia.mul_motion(&vi)));
        }
        data.v[i] = vi;
        data.a[i] = ai;
        data.f[i] = f;
    }
    for i in (0..model.joints.len()).rev() {
        let j = &model.joints[i];
        let f = data.f[i];
        data.tau[i] = j.motion_subspace().dot(&f);
        if let Some(p) = j.parent {
            let fp = data.li_m_i[i].act_force(&f);
            data.f[p] = data.f[p].add(&fp);
        }
    }
}

#!/usr/bin/env python3
"""Pinocchio reference for coop_model's tests (independent implementation of the same algorithms).

stdin: JSON {"urdf": path, "frame": link, "joint_names": [names in the caller's q order],
             "root_frame": optional link (express results relative to it: chain models),
             "cases": [{"q": [...], "v": [...], "a": [...], "tau": [...]}]}
Joints of the URDF not named in joint_names stay at zero (q, v, a, tau).
stdout: JSON {"cases": [{"fk": {"translation", "rotation"}, "jacobian", "rnea", "crba", "aba", "gravity",
              "nle"}]}, all in the caller's joint order; jacobian rows (linear; angular), LOCAL_WORLD_ALIGNED.
"""
import json
import sys

import numpy as np
import pinocchio as pin


def main():
    req = json.load(sys.stdin)
    model = pin.buildModelFromUrdf(req["urdf"])
    data = model.createData()
    ids = [model.getJointId(n) for n in req["joint_names"]]
    for n, i in zip(req["joint_names"], ids):
        if i >= model.njoints:
            sys.exit(f"model_pinocchio_ref: joint {n} not in {req['urdf']}")
        if model.joints[i].nq != 1 or model.joints[i].nv != 1:
            sys.exit(f"model_pinocchio_ref: joint {n} is not a 1-DoF joint in Pinocchio")
    iq = [model.joints[i].idx_q for i in ids]
    iv = [model.joints[i].idx_v for i in ids]
    fid = model.getFrameId(req["frame"], pin.BODY)
    if fid >= model.nframes:
        sys.exit(f"model_pinocchio_ref: no body frame {req['frame']}")
    root = req.get("root_frame")
    rid = model.getFrameId(root, pin.BODY) if root else None

    out = []
    for c in req["cases"]:
        q = pin.neutral(model)
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        tau = np.zeros(model.nv)
        q[iq] = c["q"]
        v[iv] = c.get("v", [0.0] * len(iv))
        a[iv] = c.get("a", [0.0] * len(iv))
        tau[iv] = c.get("tau", [0.0] * len(iv))

        pin.framesForwardKinematics(model, data, q)
        o_m_f = data.oMf[fid]
        jac = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:, iv]
        if rid is not None:
            o_m_r = data.oMf[rid]
            o_m_f = o_m_r.inverse() * o_m_f
            rt = o_m_r.rotation.T
            jac = np.vstack([rt @ jac[:3], rt @ jac[3:]])
        rnea = pin.rnea(model, data, q, v, a)[iv]
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        m = m[np.ix_(iv, iv)]
        ddq = pin.aba(model, data, q, v, tau)[iv]
        g = pin.computeGeneralizedGravity(model, data, q)[iv]
        nle = pin.nonLinearEffects(model, data, q, v)[iv]
        out.append({
            "fk": {"translation": o_m_f.translation.tolist(), "rotation": o_m_f.rotation.tolist()},
            "jacobian": jac.tolist(),
            "rnea": rnea.tolist(),
            "crba": m.tolist(),
            "aba": ddq.tolist(),
            "gravity": g.tolist(),
            "nle": nle.tolist(),
        })
    json.dump({"cases": out}, sys.stdout)


if __name__ == "__main__":
    main()

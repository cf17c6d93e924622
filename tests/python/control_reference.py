"""Independent numpy reference for coop_control (used by nodes/control/tests/integration/python_reference.rs).

Reads a JSON job on stdin, writes JSON results on stdout:
- impedance: exact zero-order-hold discretisation of M x'' + D x' + K x = u at Ts, computed here by
  scaling and squaring of a Taylor series of the augmented matrix exponential (not nalgebra's Pade).
- grasp: grasp matrix (23) and the printed no-squeeze pseudo-inverse (25) built from the paper's formula,
  internal (24) and external (26) parts of given wrenches.
- drift: the 5 degree bias drift (R_z(-delta) - I) p for given object positions.
"""
import json
import sys

import numpy as np


def expm(a):
    n = np.linalg.norm(a, 1)
    s = max(0, int(np.ceil(np.log2(n))) + 1) if n > 0.5 else 0
    a = a / (2.0 ** s)
    e = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 30):
        term = term @ a / k
        e = e + term
    for _ in range(s):
        e = e @ e
    return e


def zoh(m, d, k, ts):
    minv = np.linalg.inv(m)
    a = np.zeros((12, 12))
    a[:6, 6:] = np.eye(6)
    a[6:, :6] = -minv @ k
    a[6:, 6:] = -minv @ d
    b = np.zeros((12, 6))
    b[6:, :] = minv
    aug = np.zeros((18, 18))
    aug[:12, :12] = a * ts
    aug[:12, 12:] = b * ts
    e = expm(aug)
    return e[:12, :12], e[:12, 12:]


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def grasp(rhos, f):
    n = len(rhos)
    g = np.zeros((6, 6 * n))
    top = np.zeros((6, 6 * n))
    for i, r in enumerate(rhos):
        gi = np.eye(6)
        gi[3:, :3] = skew(r)
        g[:, 6 * i:6 * i + 6] = gi
        bi = np.eye(6)
        bi[:3, 3:] = skew(r)
        top[:, 6 * i:6 * i + 6] = bi
    gdag = top.T / n
    fv = np.concatenate(f)
    ext = gdag @ g @ fv
    return g, gdag, fv - ext, ext


def main():
    job = json.load(sys.stdin)
    out = {}
    imp = []
    for case in job["impedance"]:
        phi, gam = zoh(np.array(case["m"]), np.array(case["d"]), np.array(case["k"]), case["ts"])
        imp.append({"phi": phi.tolist(), "gamma": gam.tolist(),
                    "spectral_radius": float(max(abs(np.linalg.eigvals(phi))))})
    out["impedance"] = imp
    g, gdag, fint, fext = grasp([np.array(r) for r in job["grasp"]["rho"]], [np.array(x) for x in job["grasp"]["f"]])
    out["grasp"] = {"g_gdag": (g @ gdag).tolist(), "internal": fint.tolist(), "external": fext.tolist()}
    delta = job["drift"]["delta"]
    c, s = np.cos(-delta), np.sin(-delta)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    out["drift"] = [((rz - np.eye(3)) @ np.array(p)).tolist() for p in job["drift"]["p"]]
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()

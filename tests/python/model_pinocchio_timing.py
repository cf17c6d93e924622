#!/usr/bin/env python3
"""Time Pinocchio on urdf/lwr4plus.urdf with timeit, for comparison with `cargo bench -p coop_model`.

    .venv/bin/python tests/python/model_pinocchio_timing.py

Numbers include the Python binding overhead (argument conversion, call dispatch); the line "binding overhead"
times a trivial bound call (`model.existFrame`) as an estimate of it. Same state as the criterion benches.
"""
import os
import timeit

import numpy as np
import pinocchio as pin

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
model = pin.buildModelFromUrdf(os.path.join(ROOT, "urdf", "lwr4plus.urdf"))
data = model.createData()
q = np.array([0.3, -0.7, 1.1, 1.4, -0.5, 0.9, -1.2])
v = np.array([0.5, -0.2, 0.8, -1.0, 0.3, 0.6, -0.4])
a = np.array([1.0, 0.4, -0.3, 0.2, -0.9, 0.5, 0.7])
ee = model.getFrameId("lwr_ee")
LWA = pin.LOCAL_WORLD_ALIGNED

cases = {
    "binding overhead (existFrame)": lambda: model.existFrame("lwr_ee"),
    "dynamics/rnea_lwr4plus": lambda: pin.rnea(model, data, q, v, a),
    "dynamics/crba_lwr4plus": lambda: pin.crba(model, data, q),
    "dynamics/aba_lwr4plus": lambda: pin.aba(model, data, q, v, a),
    "kinematics/fk_jacobian_lwr4plus": lambda: pin.computeFrameJacobian(model, data, q, ee, LWA),
}
for name, f in cases.items():
    t = timeit.Timer(f)
    n, _ = t.autorange()
    runs = sorted(min(t.repeat(repeat=1, number=n)) / n for _ in range(7))
    print(f"{name:36s} median {runs[3] * 1e6:7.3f} us   min {runs[0] * 1e6:7.3f} us")

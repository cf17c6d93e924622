#!/usr/bin/env python3
"""Time Pinocchio's C++ algorithms (no Python overhead) on urdf/lwr4plus.urdf, for comparison with
`cargo bench -p coop_model`. Needs g++ and Eigen 3 headers (`apt-get install libeigen3-dev`); uses the
Pinocchio headers and library of the venv's `pin` package.

    .venv/bin/python tests/python/model_pinocchio_cpp_timing.py

The URDF is parsed by Pinocchio (Python), written as text and rebuilt joint by joint in C++
(nodes/model/benches/pinocchio_cpp/bench.cpp); a check compares the rebuilt model's RNEA with Python's.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
PREFIX = os.path.join(os.path.dirname(pin.__file__), "..", "..", "..", "..", "cmeel.prefix")
PREFIX = os.path.abspath(PREFIX) if os.path.isdir(PREFIX) else os.path.join(sys.prefix, "lib",
                                                                             "python3.11", "site-packages",
                                                                             "cmeel.prefix")


def main():
    model = pin.buildModelFromUrdf(os.path.join(ROOT, "urdf", "lwr4plus.urdf"))
    tmp = tempfile.mkdtemp(prefix="coop_model_pin_")
    txt = os.path.join(tmp, "lwr4plus.txt")
    with open(txt, "w") as f:
        f.write(f"{model.njoints - 1}\n")
        for i in range(1, model.njoints):
            j = model.joints[i]
            M = model.jointPlacements[i]
            Y = model.inertias[i]
            axis = getattr(j.extract(), "axis", np.array([0.0, 0.0, 1.0])) if j.shortname() != "JointModelRZ" \
                else np.array([0.0, 0.0, 1.0])
            vals = [*M.rotation.flatten(), *M.translation, *axis, Y.mass, *Y.lever]
            I = Y.inertia
            vals += [I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]]
            f.write(f"{model.names[i]} {j.shortname()} {model.parents[i]} " + " ".join(repr(float(x)) for x in vals) + "\n")
        fr = model.frames[model.getFrameId("lwr_ee")]
        f.write(f"lwr_ee {fr.parentJoint} " + " ".join(repr(float(x)) for x in [*fr.placement.rotation.flatten(),
                                                                                 *fr.placement.translation]) + "\n")
    # compiling Pinocchio takes minutes: keep the executable between runs
    build = os.path.join(tempfile.gettempdir(), "coop_model_pinocchio_cpp")
    os.makedirs(build, exist_ok=True)
    exe = os.path.join(build, "bench")
    src = os.path.join(ROOT, "nodes/model/benches/pinocchio_cpp/bench.cpp")
    cmd = ["g++", "-O3", "-march=native", "-DNDEBUG", "-std=c++17",
           # the compile definitions of pinocchio::pinocchio_headers (lib/cmake/pinocchio/pinocchioTargets.cmake)
           "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
           "-DBOOST_FUSION_INVOKE_MAX_ARITY=12", f"-I{PREFIX}/include", "-I/usr/include/eigen3",
           src, f"-L{PREFIX}/lib",
           "-lpinocchio_default", f"-Wl,-rpath,{PREFIX}/lib", "-o", exe]
    if not os.path.exists(exe) or os.path.getmtime(exe) < os.path.getmtime(src):
        subprocess.run(cmd + ["-w"], check=True)
    out = subprocess.run([exe, txt], check=True, capture_output=True, text=True).stdout
    lines = out.splitlines()
    # the rebuilt C++ model must be the URDF model
    q = np.array([0.3, -0.7, 1.1, 1.4, -0.5, 0.9, -1.2])
    v = np.array([0.5, -0.2, 0.8, -1.0, 0.3, 0.6, -0.4])
    a = np.array([1.0, 0.4, -0.3, 0.2, -0.9, 0.5, 0.7])
    ref = pin.rnea(model, model.createData(), q, v, a)
    cpp = np.array([float(x) for x in lines[0].split(":")[1].split()])
    assert np.allclose(cpp, ref, atol=1e-10), (cpp, ref)
    print(f"Pinocchio {pin.__version__} C++ (g++ -O3 -march=native, header-only), LWR 4+ "
          f"(rebuilt model checked: RNEA equal to Python's to {np.abs(cpp - ref).max():.1e}):")
    print("\n".join(lines[1:]))


if __name__ == "__main__":
    main()

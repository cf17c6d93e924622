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
    exe = os.path.join(tmp, "bench")
    cmd = ["g++", "-O3", "-march=native", "-DNDEBUG", "-std=c++17",
           # the compile definitions of pinocchio::pinocchio_headers (lib/cmake/pinocchio/pinocchioTargets.cmake)
           "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
           "-DBOOST_FUSION_INVOKE_MAX_ARITY=12", f"-I{PREFIX}/include", "-I/usr/include/eigen3",
           os.path.join(ROOT, "nodes/model/benches/pinocchio_cpp/bench.cpp"), f"-L{PREFIX}/lib",
           "-lpinocchio_default", f"-Wl,-rpath,{PREFIX}/lib", "-o", exe]
    subprocess.run(cmd, check=True)
    print(f"Pinocchio {pin.__version__} C++ (g++ -O3 -march=native), LWR 4+:")
    subprocess.run([exe, txt], check=True)


if __name__ == "__main__":
    main()

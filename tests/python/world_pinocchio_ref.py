#!/usr/bin/env python3
"""Independent reference for coop_world's tests (Pinocchio on the FULL robot URDF, not the extracted chain).

stdin: JSON {"cases": [{"urdf": path, "joint_names": [...], "q": [...] (true joint positions of the arm),
          "platform": [x, y, phi], "ee_frame": link, "sensor_frame": link,
          "object": {"position": [3], "wxyz": [4]}, "grasp": {"rho": [3], "wxyz": [4]},
          "wrench_world": [6] (force; torque) at "point": [3]}]}
Joints of the URDF not named stay at zero.
stdout: JSON {"cases": [{"ee": {"translation", "rotation"}, "sensor": {...}, "grasp": {...},
          "wrench_sensor": [6]}]}: world poses (rotation as a row-major 3x3), and the wrench expressed in the
          sensor frame at its origin.
"""
import json
import sys

import numpy as np
import pinocchio as pin


def quat(wxyz):
    w, x, y, z = wxyz
    return pin.Quaternion(w, x, y, z).normalized().matrix()


def pose(m):
    return {"translation": list(m.translation), "rotation": [list(r) for r in m.rotation]}


def main():
    req = json.load(sys.stdin)
    out = []
    models = {}
    for c in req["cases"]:
        if c["urdf"] not in models:
            mdl = pin.buildModelFromUrdf(c["urdf"])
            models[c["urdf"]] = (mdl, mdl.createData())
        model, data = models[c["urdf"]]
        q = pin.neutral(model)
        for name, val in zip(c["joint_names"], c["q"]):
            jid = model.getJointId(name)
            if jid >= model.njoints:
                sys.exit(f"world_pinocchio_ref: joint {name} not in {c['urdf']}")
            q[model.joints[jid].idx_q] = val
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        x, y, phi = c["platform"]
        o_m_b = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, phi), np.array([x, y, 0.0]))

        def world(link):
            fid = model.getFrameId(link)
            if fid >= model.nframes:
                sys.exit(f"world_pinocchio_ref: no frame {link}")
            return o_m_b * data.oMf[fid]

        ee = world(c["ee_frame"])
        sensor = world(c["sensor_frame"])
        obj = pin.SE3(quat(c["object"]["wxyz"]), np.array(c["object"]["position"]))
        grasp = obj * pin.SE3(quat(c["grasp"]["wxyz"]), np.array(c["grasp"]["rho"]))
        # Wrench given in world axes at "point": a force in the frame (I, point); move it to the sensor frame.
        at_point = pin.SE3(np.eye(3), np.array(c["point"]))
        w = np.array(c["wrench_world"])
        f = pin.Force(w[:3], w[3:])
        f_s = (sensor.inverse() * at_point).act(f)
        out.append({"ee": pose(ee), "sensor": pose(sensor), "grasp": pose(grasp),
                    "wrench_sensor": list(f_s.linear) + list(f_s.angular)})
    json.dump({"cases": out}, sys.stdout)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Generates the issue-9 scenario experiment sources params/experiments/scenario_*.yaml (and the world
files params/world_load.yaml, params/world_push.yaml) from the paper's experiment sources, so every scenario
is the paper's team with only the differences the scenario names; a team fact it changes (an arm's grasp
estimate, the object's mass) is an override of the paper's team description (params/teams/paper.yaml), never
a node parameter. Run from the workspace root, then expand the sources into params/scenario_*.yaml:

    .venv/bin/python nodes/scenarios/gen_params.py && cargo run -p coop_param_schema -- --write

`--check` writes nothing and fails when a file differs from what it would write (tests/python).
"""
import copy
import math
import pathlib

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
P = ROOT / "params"
E = P / "experiments"
PAPER_TEAM = yaml.safe_load((P / "teams" / "paper.yaml").read_text())
ARMS = list(PAPER_TEAM["arms"])
# the team's grasp points (arm_id order) that the options' team model is built from (team.rho): the paper
# team's, also where a scenario perturbs one arm's own estimate
TEAM_RHO = [x for a in PAPER_TEAM["arms"].values() for x in a["grasp"]["rho"]]
# requested object impedance of the impedance scenario (object frame, at the centre of mass): per arm
# diag(400 I3, .) N/m, rotational = 4 k_r + 400 s with the grasp spread s = (0.272, 0.6084, 0.8804) m^2
OBJECT_M = [24.0, 24.0, 24.0, 3.632, 5.6504, 7.2824]
OBJECT_D = [400.0, 400.0, 400.0, 67.2, 100.84, 128.0]
OBJECT_K = [1600.0, 1600.0, 1600.0, 148.8, 283.36, 400.0]
BIAS5 = [0.999, 0.0, 0.0, 0.0436]  # the paper's biased eta4 (w, x, y, z): 5 deg about z


def load(name):
    return yaml.safe_load((E / name).read_text())


def merge(base, over):
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            merge(base[k], v)
        else:
            base[k] = v


def team_override(doc, what):
    """Merges `what` (a part of a team description) over the source's team: `team: FILE` becomes
    `team: {extends: FILE, ...}`."""
    t = doc["team"]
    if isinstance(t, str):
        t = {"extends": t}
    merge(t, what)
    doc["team"] = t


def arm(doc, a):
    return doc[f"/{a}/arm"]["ros__parameters"]


def options(doc, feedback, estimation, shares=None, estimating=(3,), what=("orientation", "position")):
    """estimating: indices of the arms whose grasp is estimated; the others are frozen (reference_arm).
    With only arm 1 frozen, the unbiased arms 2 and 3 also descend their own share of the internal force
    the bias of arm 4 causes and ran to the 10 deg cone in 7.5 s runs (issue 9 report); so by default only
    the suspect arm estimates."""
    for i, a in enumerate(ARMS):
        p = arm(doc, a)
        p["team"] = {"rho": TEAM_RHO}
        if feedback:
            # translational feedback only (max_rotation 0): the rotational part, which regulates each grasp
            # towards the moment -rho_i x m g / N of the no-squeeze share (25) (3.1 N m about y, 0.31 rad on
            # the 10 N m/rad arms), leaks into the object's pitch, a rigid mode nothing observes or corrects;
            # the pitched object then follows its body-frame velocity down. Measured on the transport (15 s,
            # feedback alone): pitch 7.9 deg and 9.5 cm sink with max_rotation 0.2, 6.6 deg with 0.6, 0.5 deg
            # and 4 mm with 0 (full 52 s run with 0.2: 12 deg, 0.35 m sink, path error 0.39 m)
            p["internal_force_feedback"] = {"enabled": True, "gain": 2.0, "max_translation": 0.1,
                                            "max_rotation": 0.0}
        if estimation:
            # constant internal forces (the ~1.4 N grip squeeze and vertical preload of arm 4 at rest, the
            # encoder-offset forces of arms 1-2) are no grasp error: the 10 s washout removes them (and
            # their slow changes along the path), so the dead zone only covers the sensor noise (0.3 N).
            # Measured (full runs, issue 9 note of session 4): with the former 2.5 N dead zone and no
            # washout the estimate stalls on the dead zone: transport 1.16 deg (the error traded between
            # pitch and yaw on the 12.5 mm circle where K |drift| = 2.5 N), arc 1.48 cm; with 0.3 N and the
            # 10 s washout 0.38 deg (within 0.5 deg after 7.7 s) and 0.36 cm.
            # Arm 1 is the team's reference (reference_arm_id): with every arm estimating the common
            # mode is free and the estimates diverge (transport: 8.3 deg, path error 68 cm).
            p["grasp_estimation"] = {"enabled": True, "reference_arm": i not in estimating,
                                     "reference_arm_id": 1, "max_angle": 10.0,
                                     "max_distance": 0.15, "dead_zone_force": 0.3,
                                     "washout_time_constant": 10.0,
                                     "dead_zone_torque": 0.1, "orientation": "orientation" in what,
                                     "position": "position" in what}
        if shares:
            p["load_share"] = shares


def trajectory(doc, kind, **kw):
    t = doc["/object_trajectory"]["ros__parameters"]
    t["kind"] = kind
    for k, v in kw.items():
        t[k] = v


def sim(doc, **kw):
    doc["/sim_bridge"]["ros__parameters"].update(kw)


# what this run wrote (path -> text); with --check nothing is written and the files are compared instead
WRITTEN = {}


def emit(path, text):
    WRITTEN[path] = text


def write(name, doc, what):
    # the internal wrench node is told the paper team's grasps, which are the world's TRUE grasps, not the
    # scenario's perturbed estimates: /object/internal_wrench is the stress the object feels (README)
    doc = {"team": doc["team"], "internal_wrench_team": "../teams/paper.yaml",
           **{k: v for k, v in doc.items() if k != "team"}}
    text = "# GENERATED by nodes/scenarios/gen_params.py (edit that, not this).\n# " + what + "\n"
    def block(key, value, pad):
        # the node sections and their ros__parameters in block style (what the team expansion reads)
        body = "".join(yaml.safe_dump({k: v}, sort_keys=False, width=120,
                                      default_flow_style=None if isinstance(v, (dict, list)) else False)
                       for k, v in value.items())
        return key + ":\n" + "".join(pad + line + "\n" for line in body.splitlines())

    for key, value in doc.items():
        if key in ("team", "internal_wrench_team") and isinstance(value, str):
            text += f"{key}: {value}\n"
        elif key == "team":
            text += block("team", value, "  ")
        else:
            text += key + ":\n" + block("  ros__parameters", value["ros__parameters"], "    ")
    emit(E / name, text)


def variants(name, base, what, on):
    """Writes scenario_<name>_off.yaml (base) and scenario_<name>_on.yaml (base + on(doc))."""
    write(f"scenario_{name}_off.yaml", base, what + " Options off (the paper's controller).")
    d = copy.deepcopy(base)
    on(d)
    write(f"scenario_{name}_on.yaml", d, what + " Options on.")


def main():
    biased = load("paper_biased.yaml")
    unbiased = load("paper_unbiased.yaml")

    # 1. straight 5 m transport at 0.1 m/s with 0.1 m/s^2 ramps, 5 deg bias on grasp 4 (estimate)
    d = copy.deepcopy(biased)
    trajectory(d, "line", line={"direction": [1.0, 0.0, 0.0], "length": 5.0, "speed": 0.1, "accel": 0.1})
    sim(d, duration=52.0)
    variants("transport", d, "Straight 5 m transport (+x) at 0.1 m/s, 0.1 m/s^2 ramps, 5 deg bias on the "
             "estimated grasp 4 (world unchanged).",
             lambda x: options(x, True, True, what=("orientation",)))

    # 2. grasp point 4 off by (10, 5) cm (estimate) on a rotating arc
    d = copy.deepcopy(unbiased)
    team_override(d, {"arms": {"arm4": {"grasp": {"rho": [-0.29, 0.33, 0.0]}}}})
    trajectory(d, "arc", arc={"radius": 1.0, "angle": math.pi / 2, "speed": 0.05, "accel": 0.05,
                              "angular_speed": 0.05, "angular_accel": 0.05})
    sim(d, duration=34.0)
    variants("arc", d, "Rotating arc (radius 1 m, 90 deg, 0.05 rad/s), estimated grasp point 4 off by "
             "(+10, +5) cm (world unchanged).",
             # position only: estimating both, the grasp-point error drove eta_4 to the 10 deg cone in 1 s
             lambda x: options(x, True, True, what=("position",)))

    # 3. object at rest, pushes of 20 N (+x) and 30 N m (about z)
    w = yaml.safe_load((P / "world_paper.yaml").read_text())
    w["external_wrenches"] = [
        {"start": 1.2, "duration": 2.3, "ramp": 0.3, "wrench": [20.0, 0.0, 0.0, 0.0, 0.0, 0.0]},
        {"start": 4.2, "duration": 2.6, "ramp": 0.3, "wrench": [0.0, 0.0, 0.0, 0.0, 0.0, 30.0]},
    ]
    emit(P / "world_push.yaml",
        "# GENERATED by nodes/scenarios/gen_params.py. The paper's world (world_paper.yaml) with two pushes on\n"
        "# the object at rest: 20 N along +x from 1.2 s (0.3 s ramps, 2.3 s), 30 N m about z from 4.2 s (2.6 s).\n"
        + yaml.safe_dump(w, sort_keys=False, default_flow_style=None, width=120))
    d = copy.deepcopy(unbiased)
    trajectory(d, "hold", hold={"duration": 7.5})
    sim(d, duration=7.5, world_file="params/world_push.yaml")
    variants("push", d, "Object at rest, pushes of 20 N (+x, 1.2-3.8 s) and 30 N m (about z, 4.2-7.1 s) "
             "(params/world_push.yaml).", lambda x: options(x, True, False))

    # 3b. object impedance as the user's parameter (item 4): the same pushes, every arm's impedance derived
    # from a requested object impedance (twice the paper's translational stiffness, 400 N m/rad about z, damped
    # near critically so the push plateaus settle inside the summary windows) vs the paper's arm impedances
    d = copy.deepcopy(unbiased)
    trajectory(d, "hold", hold={"duration": 7.5})
    sim(d, duration=7.5, world_file="params/world_push.yaml")

    def object_impedance(x):
        for i, a in enumerate(ARMS):
            p = arm(x, a)
            p["team"] = {"rho": TEAM_RHO}
            # object frame in the arm's root (platform) frame: robot 1 faces -x (180 deg about z)
            p["object_impedance"] = {"enabled": True, "mass": OBJECT_M, "damping": OBJECT_D,
                                     "stiffness": OBJECT_K,
                                     "object_orientation": [0.0, 0.0, 0.0, 1.0] if i < 2 else [1.0, 0.0, 0.0, 0.0]}

    variants("impedance", d, "Object at rest, the pushes of params/world_push.yaml; on: every arm's impedance "
             f"from the requested object impedance M_o {OBJECT_M}, D_o {OBJECT_D}, K_o {OBJECT_K} "
             "(off: the paper's arm impedances, K_o = (800 I3, 94.4, 161.68, 216.08)).", object_impedance)

    # 4. 100 N load, capacity shares (0.3, 0.2, 0.2, 0.3)
    m = 100.0 / 9.81
    w = yaml.safe_load((P / "world_paper.yaml").read_text())
    s = m / w["object"]["mass"]
    w["object"]["mass"] = m
    w["object"]["inertia"] = [x * s for x in w["object"]["inertia"]]
    emit(P / "world_load.yaml",
        "# GENERATED by nodes/scenarios/gen_params.py. The paper's world with a 100 N object (10.19 kg, the\n"
        "# frame's inertia scaled with the mass).\n"
        + yaml.safe_dump(w, sort_keys=False, default_flow_style=None, width=120))
    d = copy.deepcopy(unbiased)
    team_override(d, {"object": {"mass": m}})
    for a in ARMS:
        arm(d, a)["load_share"] = [0.3, 0.2, 0.2, 0.3]
    trajectory(d, "hold", hold={"duration": 7.5})
    sim(d, duration=7.5, world_file="params/world_load.yaml")
    variants("load", d, "100 N object at rest, capacity shares (0.3, 0.2, 0.2, 0.3) in every arm's gravity "
             "compensation (params/world_load.yaml).",
             lambda x: options(x, True, False, [0.3, 0.2, 0.2, 0.3]))

    # 5. the paper's figure eight with the 5 deg bias
    variants("eight", copy.deepcopy(biased), "The paper's figure eight with the 5 deg bias on grasp 4 "
             "(= paper_biased.yaml).",
             lambda x: options(x, True, True, what=("orientation",)))


if __name__ == "__main__":
    import sys
    main()
    if "--check" in sys.argv[1:]:
        stale = [str(p.relative_to(ROOT)) for p, t in WRITTEN.items() if not p.exists() or p.read_text() != t]
        if stale:
            sys.exit("gen_params.py: not what the generator writes (run it): " + ", ".join(stale))
        print(f"{len(WRITTEN)} generated files match nodes/scenarios/gen_params.py")
    else:
        for p, t in WRITTEN.items():
            p.write_text(t)

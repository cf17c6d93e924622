# The paper's experiment, biased run (section IV-B): identical to paper_unbiased.yaml except that arm 4's
# ESTIMATED grasp orientation is rotated by 5 degrees about z: /arm4/arm grasp.eta = (0.999, 0, 0, 0.0436)
# (w, x, y, z). The true grasp (world_paper.yaml) is unchanged, so arm 4 is commanded about 2 cm too far in x
# on the upper loop. Everything else is the same as in the unbiased run. The internal wrench (24), live
# (/internal_wrench) and offline (coop-analyze), uses the grasps the controllers use, arm 4's biased estimate
# included: the paper extracts the internal component of the recorded end-effector forces "according to (24)",
# with the grasp matrix of the estimates it lists, and a robot knows no other (ARCHITECTURE.md, equation (24)).
# Every node of the suite.
team:                         # the paper's team, arm 4's estimated grasp orientation rotated by 5 deg about z
  extends: ../teams/paper.yaml
  arms:
    arm4:
      grasp:
        eta: [0.999, 0.0, 0.0, 0.0436]
/**:
  ros__parameters:
    mode: lockstep
    ts: 0.001
    use_sim_time: true
/sim_bridge:
  ros__parameters:
    duration: 42.0          # the figure eight lasts 2 T + ramp = 41 s; then 1 s of hold
    world_file: params/world_paper.yaml
/arm1/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0             # the simulated JR3 is tared with the gripper mounted
      com: [0.0, 0.0, 0.0]
/arm2/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0             # the simulated JR3 is tared with the gripper mounted
      com: [0.0, 0.0, 0.0]
/arm3/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0             # the simulated JR3 is tared with the gripper mounted
      com: [0.0, 0.0, 0.0]
/arm4/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0             # the simulated JR3 is tared with the gripper mounted
      com: [0.0, 0.0, 0.0]
/platform1/base_coordinator:
  ros__parameters:
    c_x: 0.5                # gains of (31): the paper gives none
    c_y: 0.5
    c_phi: 0.5
    d_x: 0.80               # m (section IV-B)
    d_y: 0.0
    d_phi: 0.0
/platform2/base_coordinator:
  ros__parameters:
    c_x: 0.5                # gains of (31): the paper gives none
    c_y: 0.5
    c_phi: 0.5
    d_x: 0.80               # m (section IV-B)
    d_y: 0.0
    d_phi: 0.0
/object_trajectory:
  ros__parameters:
    kind: figure_eight      # section IV-B: two circles of d = 0.5 m, T = 20 s each, from the start point
    figure_eight:
      diameter: 0.5
      period: 20.0
      ramp: 1.0
    start:
      position: [0.0, 0.0, 0.9]   # = the world file's object position
/internal_wrench:
  ros__parameters:
    filter_window: 0.3      # s, the paper's moving average (summary statistics)

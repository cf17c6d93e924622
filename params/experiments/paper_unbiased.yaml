# The paper's experiment, unbiased run (section IV-B; ARCHITECTURE.md, the experiment as data).
# Team layout: 4 arms, 2 platforms.
# Start the whole suite with: launch_scripts/team.sh --params params/paper_unbiased.yaml
# The team (robots, arms, links, estimated grasps, object mass) is params/teams/paper.yaml; the TRUE world
# (same grasps, encoder offsets, arm 4's gripper squeeze, wheel delay/lag) is params/world_paper.yaml.
# Every node of the suite.
team: ../teams/paper.yaml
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

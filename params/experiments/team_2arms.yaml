# Team size is a file change: 2 arms on one platform (robot2.urdf, two LWR 4+), the world in world_2arms.yaml.
# launch_scripts/team.sh --params params/team_2arms.yaml
team: ../teams/two_arms.yaml
/**:
  ros__parameters:
    mode: lockstep
    ts: 0.001
    use_sim_time: true
/sim_bridge:
  ros__parameters:
    world_file: params/world_2arms.yaml
/arm1/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0
      com: [0.0, 0.0, 0.0]
/arm2/arm:
  ros__parameters:
    gravity_compensation: true
    impedance:
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    tool:
      mass: 0.0
      com: [0.0, 0.0, 0.0]
/platform1/base_coordinator:
  ros__parameters:
    c_x: 0.5
    c_y: 0.5
    c_phi: 0.5
    d_x: 0.80
    d_y: 0.0
    d_phi: 0.0
/object_trajectory:
  ros__parameters:
    kind: figure_eight
    figure_eight:
      diameter: 0.5
      period: 20.0
      ramp: 1.0
    start:
      position: [0.0, 0.0, 0.9]
/internal_wrench:
  ros__parameters:
    filter_window: 0.3

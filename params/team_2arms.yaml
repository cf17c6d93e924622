# Team size is a file change: 2 arms on one platform (robot2.urdf, two LWR 4+), the world in world_2arms.yaml.
# launch_scripts/team.sh --params params/team_2arms.yaml
/**:
  ros__parameters:
    mode: lockstep
    ts: 0.001
    use_sim_time: true
/sim_bridge:
  ros__parameters:
    world_file: params/world_2arms.yaml
    team:
      arms: [arm1, arm2]
      platforms: [platform1]
      robots: [robot1]
/arm1/arm:
  ros__parameters:
    arm_id: 1
    platform: platform1
    urdf: urdf/robot2.urdf
    root_link: base_link
    tip_link: right_lwr_ee
    sensor_link: right_lwr_ft_sensor
    grasp:
      rho: [0.0, -0.28, 0.0]
      eta: [1.0, 0.0, 0.0, 0.0]
    n_arms: 2
    object:
      mass: 1.5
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
    arm_id: 2
    platform: platform1
    urdf: urdf/robot2.urdf
    root_link: base_link
    tip_link: left_lwr_ee
    sensor_link: left_lwr_ft_sensor
    grasp:
      rho: [0.0, 0.28, 0.0]
      eta: [1.0, 0.0, 0.0, 0.0]
    n_arms: 2
    object:
      mass: 1.5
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
    platform: platform1
    arms: [arm2, arm1]      # left, right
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
    arms: [arm1, arm2]
/internal_wrench:
  ros__parameters:
    arms: [arm1, arm2]
    grasp:
      rho: [0.0, -0.28, 0.0, 0.0, 0.28, 0.0]
      eta: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    urdfs: [urdf/robot2.urdf, urdf/robot2.urdf]
    root_links: [base_link, base_link]
    tip_links: [right_lwr_ee, left_lwr_ee]
    sensor_links: [right_lwr_ft_sensor, left_lwr_ft_sensor]
    filter_window: 0.3

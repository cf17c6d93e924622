# Team size is a file change: 2 arms on one platform (robot2.urdf, two LWR 4+) holding a 1.5 kg object;
# the world is params/world_2arms.yaml. Expanded into every node's parameters by
# `cargo run -p coop_param_schema -- --write` (params/experiments/team_2arms.yaml names it).
object:
  mass: 1.5
robots:
  robot1: {platform: platform1, urdf: urdf/robot2.urdf, root_link: base_link}
arms:
  arm1:
    robot: robot1
    side: right
    tip_link: right_lwr_ee
    sensor_link: right_lwr_ft_sensor
    grasp: {rho: [0.0, -0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
  arm2:
    robot: robot1
    side: left
    tip_link: left_lwr_ee
    sensor_link: left_lwr_ft_sensor
    grasp: {rho: [0.0, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}

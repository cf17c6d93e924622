# The paper's team (section IV-A): two omnidirectional mobile platforms, robot 1 with two KUKA iiwa arms
# and robot 2 with two KUKA LWR 4+ arms, carrying a 3.2 kg aluminium frame together. Each arm's grasp is
# the controllers' estimate (section IV-B's ruler-measured grasps, rho3 with the paper's sign misprint
# corrected to -0.39); the TRUE grasps are the world's (params/world_paper.yaml).
# This file is the one place these team facts are written: `cargo run -p coop_param_schema -- --write`
# expands it into every node's parameters of each experiment that names it (params/experiments/).
object:
  mass: 3.2                   # kg (section IV-A), the load every arm's gravity compensation shares
robots:                       # team.robots / team.platforms in this order
  robot1: {platform: platform1, urdf: urdf/robot1.urdf, root_link: base_link}
  robot2: {platform: platform2, urdf: urdf/robot2.urdf, root_link: base_link}
arms:                         # arm_id 1, 2, 3, 4 in this order; grasp: rho (m), eta (w, x, y, z)
  arm1:
    robot: robot1
    side: left
    tip_link: left_iiwa_ee
    sensor_link: left_iiwa_ft_sensor
    grasp: {rho: [0.39, -0.24, 0.0], eta: [0.0, 0.0, 0.0, 1.0]}
  arm2:
    robot: robot1
    side: right
    tip_link: right_iiwa_ee
    sensor_link: right_iiwa_ft_sensor
    grasp: {rho: [0.39, 0.24, 0.0], eta: [0.0, 0.0, 0.0, 1.0]}
  arm3:
    robot: robot2
    side: right
    tip_link: right_lwr_ee
    sensor_link: right_lwr_ft_sensor
    grasp: {rho: [-0.39, -0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
  arm4:
    robot: robot2
    side: left
    tip_link: left_lwr_ee
    sensor_link: left_lwr_ft_sensor
    grasp: {rho: [-0.39, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}

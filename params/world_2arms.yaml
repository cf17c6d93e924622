# A smaller team, as data only: one robot (robot2.urdf: two LWR 4+) on one platform carrying a 0.8 m x 0.3 m,
# 1.5 kg frame by its two long sides. Same relative geometry as robot 2 of the paper's team (grasps 0.80 m
# ahead of the platform, 0.56 m apart). Format: coop_world::WorldConfig; quaternions (w, x, y, z).
ts: 0.001
substeps: 2
gravity: [0.0, 0.0, -9.81]
seed: 2
settle_time: 0.5
urdf_dir: ../urdf
object:
  mass: 1.5
  # thin rectangular frame 0.3 m (x) x 0.8 m (y): I = m (a^2 + b^2)/12-type values for a frame, principal axes
  inertia: [0.08, 0.0113, 0.09]
  position: [0.0, 0.0, 0.9]
  orientation: [1.0, 0.0, 0.0, 0.0]
grasp_spring: {stiffness_linear: 20000.0, stiffness_angular: 200.0, damping_linear: 250.0, damping_angular: 2.5}
platforms:
  - name: platform1
    urdf: robot2.urdf
    pose: [-0.80, 0.0, 0.0]
    dynamics: {delay: 0.01, lag: 0.05, max_linear_velocity: 0.5, max_angular_velocity: 1.0, max_linear_acceleration: 1.0, max_angular_acceleration: 2.0}
arms:
  - name: arm1
    platform: 0
    root_link: base_link
    tip_link: right_lwr_ee
    sensor_link: right_lwr_ft_sensor
    grasp: {rho: [0.0, -0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [-1.18, 0.55, 0.23, 1.34, 0.16, 0.8, 0.87]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
  - name: arm2
    platform: 0
    root_link: base_link
    tip_link: left_lwr_ee
    sensor_link: left_lwr_ft_sensor
    grasp: {rho: [0.0, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [-1.19, 0.61, 0.27, 1.34, 0.22, 0.76, 0.81]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}

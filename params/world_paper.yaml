# The TRUE world of the paper's experiment (section IV; ARCHITECTURE.md, the experiment as data), read by
# sim_bridge_node (parameter world_file). Format: coop_world::WorldConfig (serde, unknown fields are refused).
# Quaternions (w, x, y, z). Paths: urdf_dir relative to this file.
#
# Object: rigid frame 1.20 m x 0.80 m, 3.2 kg, centre of mass at the world origin (x-y) at the grasp height.
# Robot 1 (two iiwa 7, robot1.urdf) stands at +x facing -x, robot 2 (two LWR 4+, robot2.urdf) at -x facing +x,
# each platform d_x = 0.80 m behind the centre of its two grasps. True grasps = the paper's estimates
# (rho3 with the sign misprint corrected to -0.39). Arm 4 closes its gripper with a 2 N squeeze along its jaw
# axis (ee y: the paper's "initial tension" offset of f4); robot 1's arms have incremental-encoder offsets of a
# few mrad (assumed values: the paper gives none). Wheel actuation: 10 ms delay, 50 ms lag (assumed; the
# arms compensate the COMMANDED platform velocity (33), so the object lags the path by about
# v (delay + lag) = 5 mm at v_max; coop_world's default 30 ms + 150 ms would give 14 mm).
ts: 0.001
substeps: 2
gravity: [0.0, 0.0, -9.81]
seed: 1
settle_time: 0.5
urdf_dir: ../urdf
object:
  mass: 3.2
  # rectangular frame 1.2 m x 0.8 m (coop_world::object::rectangular_frame_inertia)
  inertia: [0.3754666666666667, 0.6912, 1.0666666666666669]
  position: [0.0, 0.0, 0.9]
  orientation: [1.0, 0.0, 0.0, 0.0]
grasp_spring: {stiffness_linear: 20000.0, stiffness_angular: 200.0, damping_linear: 250.0, damping_angular: 2.5}
platforms:
  - name: platform1
    urdf: robot1.urdf
    pose: [1.19, 0.0, 3.141592653589793]
    dynamics: {delay: 0.01, lag: 0.05, max_linear_velocity: 0.5, max_angular_velocity: 1.0, max_linear_acceleration: 1.0, max_angular_acceleration: 2.0}
  - name: platform2
    urdf: robot2.urdf
    pose: [-1.19, 0.0, 0.0]
    dynamics: {delay: 0.01, lag: 0.05, max_linear_velocity: 0.5, max_angular_velocity: 1.0, max_linear_acceleration: 1.0, max_angular_acceleration: 2.0}
arms:
  - name: arm1
    platform: 0
    root_link: base_link
    tip_link: left_iiwa_ee
    sensor_link: left_iiwa_ft_sensor
    grasp: {rho: [0.39, -0.24, 0.0], eta: [0.0, 0.0, 0.0, 1.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [0.07, -0.48, -0.07, -1.28, -0.05, -0.8, 0.02]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
    uncertainty: {encoder_offset: [0.002, -0.0015, 0.001, 0.002, -0.001, 0.0015, 0.0]}
  - name: arm2
    platform: 0
    root_link: base_link
    tip_link: right_iiwa_ee
    sensor_link: right_iiwa_ft_sensor
    grasp: {rho: [0.39, 0.24, 0.0], eta: [0.0, 0.0, 0.0, 1.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [-0.27, -0.49, 0.12, -1.28, 0.08, -0.79, 0.11]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
    uncertainty: {encoder_offset: [-0.002, -0.0015, -0.001, 0.002, 0.001, 0.0015, 0.0]}
  - name: arm3
    platform: 1
    root_link: base_link
    tip_link: right_lwr_ee
    sensor_link: right_lwr_ft_sensor
    grasp: {rho: [-0.39, -0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [-1.18, 0.55, 0.23, 1.34, 0.16, 0.8, 0.87]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
  - name: arm4
    platform: 1
    root_link: base_link
    tip_link: left_lwr_ee
    sensor_link: left_lwr_ft_sensor
    grasp: {rho: [-0.39, 0.28, 0.0], eta: [1.0, 0.0, 0.0, 0.0]}
    gains: {kp: 2500.0, kd: 100.0}
    initial_guess: [-1.19, 0.61, 0.27, 1.34, 0.22, 0.76, 0.81]
    sensor: {noise_force: 0.1, noise_torque: 0.005, bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
    grip_closing_wrench: [0.0, 2.0, 0.0, 0.0, 0.0, 0.0]

# The hardware profile of the paper's team (issue 15): the models that make the simulated world as imperfect
# as the paper's hardware, and nothing else. A world file applies it with `extends` (coop_world::world_file):
# params/world_paper_hardware.yaml is `extends: [world_paper.yaml, hardware_paper_team.yaml]`; a scenario's
# world (push, load) takes it the same way. Lists merge element by element: platforms[k] and arms[i] below
# change the world's platform k and arm i (the paper's order: arm1 = robot 1 left ... arm4 = robot 2 left).
# Each imperfection is a physical model in coop_world with its parameters fixed BEFORE the comparison with the
# paper, never adjusted toward its numbers; the source of each value is beside it (coop_world::wheels and
# coop_world::jr3 carry the full references).
#
# Platforms (coop_world::wheels): the paper's "four-wheeled omni-directional mobile platform [17]" whose
#   "wheel-turning action" makes the force peaks at the reversal points: four independently steered and
#   driven wheels. The platform [17] could not be identified from public sources (assumed: TUM's modular
#   steered-and-driven wheel units). Steering 2 rad/s, 10 rad/s^2, 50 ms position loop: assumed (plausible
#   1-6 rad/s, 5-50 rad/s^2, 20-200 ms). Wheel layout 0.60 m x 0.50 m, radius 75 mm: assumed (plausible
#   half-lengths 0.2-0.5 m, radius 50-100 mm). Drive: the ideal profile's 10 ms delay and 50 ms lag (same
#   assumption, so the profiles differ by the wheels' steering alone). Radius errors: a few 0.1 %, different
#   per wheel and platform (assumed: tyre wear and load; plausible +-1 %): two real platforms are never identical.
# Wrist sensors (coop_world::jr3): the JR3 receiver's chain: 8 kHz, 16384 counts per full scale, filter 2
#   (125 Hz) read at 1 kHz (jr3_pci.h); full scale 200 N / 400 N / 12 N m (85M35A3 "200N12"); ADC noise
#   0.15 N / 0.009 N m per 8 kHz sample, offset random walk 0.005 N/sqrt(s), warm-up drift 0.05-0.1 N over
#   600 s: assumed (JR3 publishes none; plausible ranges in coop_world::jr3). Tared before the grasp closed
#   (bias 0), as a user does on hardware.
# Grasps (coop_world::seating): "identified using a ruler", held by Schunk PG70 parallel grippers: the true
#   grasps lie around the measured ones (the `grasp` values below, the paper's): a ruler reading on the frame,
#   1 mm per axis (assumed: 1 mm graduations read to the nearest mark; plausible 0.5-3 mm), 0.2 mm along the
#   jaws' closing axis ee y (the parallel gripper centres itself; assumed, plausible 0.1-0.5 mm), and a seating
#   rotation of 0.5 deg per axis (assumed: metal fingers on a frame profile; plausible 0.2-2 deg). Seeded by
#   `seed`: every seed seats the grippers anew.
# Jaws (coop_world::jaw): the paper's "initial tension when closing the gripper jaw", the cause it names for
#   f4's offset. Every arm's PG70 closes on a handhold that sits off the open jaws' centre line; closing pulls
#   the gripper, held against the closed others, by that misalignment along ee y, away from the grasp its
#   controller measured with the jaws open: 2 mm standard deviation (assumed: an arm jogged to a handhold by
#   eye; plausible 0.5-5 mm), clamped at 5 mm per side (assumed: the jaws opened a little beyond the
#   handhold; plausible 1 mm up to the PG70's stroke). Seeded per arm. It replaces the ideal profile's 2 N
#   squeeze on arm 4 (grip_closing_wrench), a wrench inside gripper and handhold that barely reaches the wrist.
grasp_tolerance: {position_sigma: [0.001, 0.0002, 0.001], orientation_sigma: [0.0087, 0.0087, 0.0087]}
# the same four wheels, JR3 and jaws on every platform and arm, written once (`definitions`: YAML anchors for
# the lists below, dropped after the merge; the radius errors are per platform)
definitions:
  wheels: &wheels {wheel_positions: [[0.30, 0.25], [0.30, -0.25], [-0.30, 0.25], [-0.30, -0.25]], wheel_radius: 0.075, steering_rate_limit: 2.0, steering_acceleration_limit: 10.0, steering_time_constant: 0.05, drive_lag: 0.05, command_delay: 0.01}
  jr3: &jr3 {full_scale: [200.0, 200.0, 400.0, 12.0, 12.0, 12.0], counts_per_full_scale: 16384.0, filter: 2, internal_rate: 8000.0, noise_force: 0.15, noise_torque: 0.009, drift_force: 0.005, drift_torque: 0.0003, warmup_drift: [0.05, 0.05, 0.1, 0.003, 0.003, 0.003], warmup_time_constant: 600.0}
  jaw: &jaw {misalignment_sigma: 0.002, free_play: 0.005}
platforms:
  # the wheels own the drive's delay and lag (the ideal world's 10 ms and 50 ms: command_delay, drive_lag)
  - dynamics: {delay: 0.0, lag: 0.0, wheels: {<<: *wheels, radius_error: [0.003, -0.002, 0.001, -0.004]}}
  - dynamics: {delay: 0.0, lag: 0.0, wheels: {<<: *wheels, radius_error: [-0.002, 0.004, -0.003, 0.001]}}
arms:
  # the JR3 chain's ADC noise replaces the ideal white noise
  - {sensor: {noise_force: 0.0, noise_torque: 0.0, jr3: *jr3}, jaw: *jaw}
  - {sensor: {noise_force: 0.0, noise_torque: 0.0, jr3: *jr3}, jaw: *jaw}
  - {sensor: {noise_force: 0.0, noise_torque: 0.0, jr3: *jr3}, jaw: *jaw}
  # the jaw model replaces the ideal world's 2 N squeeze on arm 4
  - {sensor: {noise_force: 0.0, noise_torque: 0.0, jr3: *jr3}, jaw: *jaw, grip_closing_wrench: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}

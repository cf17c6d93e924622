# The parameters of sim_bridge_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
sim_bridge:
  mode:
    type: string
    default_value: "lockstep"
    description: "lockstep | realtime"
    validation:
      one_of<>: [[lockstep, realtime]]
  ts:
    type: double
    default_value: 0.001
    description: "Step Ts, s (same in every node)"
    validation:
      bounds<>: [1.0e-05, 0.1]
  duration:
    type: double
    default_value: 0.0
    description: "Trajectory time after the start t_s (the supervisor's RUNNING stamp) at which the run ends (exit 0), s; 0 = forever"
    validation:
      bounds<>: [0.0, 10000000.0]
  settle_time:
    type: double
    default_value: 0.5
    description: "Warm-up of the world holding its initial configuration before step 0, s"
    validation:
      bounds<>: [0.0, 60.0]
  tf_every:
    type: int
    default_value: 10
    description: "Publish /tf every N steps (0: never)"
    validation:
      bounds<>: [0, 1000000]
  resend_timeout:
    type: double
    default_value: 0.2
    description: "Lockstep: resend step k's outputs after this wall time without all inputs, s"
    validation:
      bounds<>: [0.001, 60.0]
  team:
    arms:
      type: string_array
      default_value: ["arm1", "arm2", "arm3", "arm4"]
      read_only: true
      description: "Arm namespaces, in arm_id order (= the world file's arms)"
    platforms:
      type: string_array
      default_value: ["platform1", "platform2"]
      read_only: true
      description: "Platform namespaces (= the world file's platforms)"
    robots:
      type: string_array
      default_value: ["robot1", "robot2"]
      read_only: true
      description: "Robot description names, one per platform: /{robot}/robot_description"
  world_file:
    type: string
    default_value: "params/world_paper.yaml"
    read_only: true
    description: "coop_world::WorldConfig YAML (relative paths: to the working directory; its urdf_dir: to the file)"
  object_description:
    type: string
    default_value: "object.urdf"
    read_only: true
    description: "URDF of the object to draw, published latched on /object/robot_description (its link `object` is the object frame of /tf; relative: to the world file's urdf_dir, as the robots' URDFs); empty: none"
  world:
    grasp_rho:
      type: double_array
      default_value: []
      read_only: true
      description: "TRUE grasp points, 3 per arm, object frame, m (empty: world file)"
    grasp_eta:
      type: double_array
      default_value: []
      read_only: true
      description: "TRUE grasp orientations, 4 per arm (w, x, y, z) (empty: world file)"
    object_mass:
      type: double
      default_value: 0.0
      read_only: true
      description: "Object mass, kg (0: world file; inertia scaled alike)"
    seed:
      type: int
      default_value: -1
      read_only: true
      description: "Seed of the sensor noise (-1: world file)"
    sensor_noise:
      type: double_array
      default_value: []
      read_only: true
      description: "(force N, torque N m) noise std of every F/T sensor (empty: world file)"
    sensor_bias:
      type: double_array
      default_value: []
      read_only: true
      description: "F/T sensor bias, 6 per arm, sensor frame (empty: world file)"
    grip_closing_wrench:
      type: double_array
      default_value: []
      read_only: true
      description: "Gripper squeeze, 6 per arm, ee frame (empty: world file)"
    platform_delay:
      type: double_array
      default_value: []
      read_only: true
      description: "Wheel actuation delay per platform, s (empty: world file)"
    platform_lag:
      type: double_array
      default_value: []
      read_only: true
      description: "Wheel actuation lag per platform, s (empty: world file)"
    ideal:
      type: string_array
      default_value: []
      read_only: true
      description: "Imperfections of the world file replaced by their ideal counterparts (wheels, jr3, seating, jaw: coop_world::imperfection), e.g. for a sensitivity table (empty: none)"
  uncertainty:
    encoder_offsets:
      type: double_array
      default_value: []
      read_only: true
      description: "Encoder offsets, one per joint of every arm (7 N), rad (empty: world file)"
    arm_length_scale:
      type: double_array
      default_value: []
      read_only: true
      description: "Controller-side link-length scale per arm (empty: world file)"
  summary_file:
    type: string
    default_value: ""
    description: "JSON summary written at exit (empty: none)"
  trace_file:
    type: string
    default_value: ""
    description: "CSV trace of object/platform poses (empty: none)"
  trace_every:
    type: int
    default_value: 10
    description: "Trace every N steps"
    validation:
      bounds<>: [1, 1000000]
  fault_hold_time:
    type: double
    default_value: 3.0
    description: "After a fault stop, once the controlled stop holds the references: wait this wall time for the supervisor to resume (RUNNING), then end the run (exit 3), s"
    validation:
      bounds<>: [0.0, 1000000.0]
  cmd_vel_timeout:
    type: double
    default_value: 0.5
    description: "Realtime: a platform whose newest cmd_vel is older than this (wall) is commanded zero, as ros2_control's mobile-base controllers do (their default cmd_vel_timeout: 0.5 s), s"
    validation:
      bounds<>: [0.001, 60.0]
  linger:
    type: double
    default_value: 0.5
    description: "Wait before exit so reliable readers get the last messages, s"
    validation:
      bounds<>: [0.0, 10.0]
  fault_injection:
    wrench_spike:
      arm:
        type: string
        default_value: ""
        read_only: true
        description: "Test fault: the arm (one of team.arms) whose measured wrench gets a force spike, as a struck or glitching F/T sensor gives one; the world's true forces are untouched; empty: none"
      start:
        type: double
        default_value: 1.0
        read_only: true
        description: "Test fault: the spike begins this long after the trajectory start t_s (simulated time), s"
        validation:
          bounds<>: [0.0, 1000000.0]
      duration:
        type: double
        default_value: 0.02
        read_only: true
        description: "Test fault: how long the spike lasts (simulated time), s"
        validation:
          bounds<>: [0.001, 60.0]
      force:
        type: double_array
        default_value: [100.0, 0.0, 0.0]
        read_only: true
        description: "Test fault: the force [fx, fy, fz] added to the arm's measured force during the spike (sensor frame), N"

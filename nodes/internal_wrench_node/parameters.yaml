# The parameters of internal_wrench_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
internal_wrench:
  mode:
    type: string
    default_value: "lockstep"
    read_only: true
    description: "lockstep | realtime (both: compute each complete step)"
    validation:
      one_of<>: [[lockstep, realtime]]
  ts:
    type: double
    default_value: 0.001
    description: "Step Ts, s"
    validation:
      bounds<>: [1.0e-05, 0.1]
  arms:
    type: string_array
    default_value: ["arm1", "arm2", "arm3", "arm4"]
    read_only: true
    description: "Arm namespaces in arm_id order"
  grasp:
    rho:
      type: double_array
      default_value: []
      read_only: true
      description: "ESTIMATED grasp points, 3 per arm, object frame, m"
    eta:
      type: double_array
      default_value: []
      read_only: true
      description: "ESTIMATED grasp orientations, 4 per arm (w, x, y, z)"
  urdfs:
    type: string_array
    default_value: []
    read_only: true
    description: "URDF per arm (for the sensor -> end-effector transform)"
  root_links:
    type: string_array
    default_value: []
    read_only: true
    description: "Chain root link per arm"
  tip_links:
    type: string_array
    default_value: []
    read_only: true
    description: "End-effector (grasp) link per arm"
  sensor_links:
    type: string_array
    default_value: []
    read_only: true
    description: "F/T sensor link per arm"
  filter_window:
    type: double
    default_value: 0.3
    description: "Moving-average window of the summary statistics, s (paper: 0.3)"
    validation:
      bounds<>: [0.0, 60.0]
  summary_file:
    type: string
    default_value: ""
    description: "JSON statistics written at exit (empty: none)"

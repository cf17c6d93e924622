# The parameters of base_coordinator_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
base_coordinator:
  mode:
    type: string
    default_value: "lockstep"
    read_only: true
    description: "lockstep | realtime"
    validation:
      one_of<>: [[lockstep, realtime]]
  ts:
    type: double
    default_value: 0.001
    read_only: true
    description: "Sample time Ts [s]"
    validation:
      bounds<>: [1.0e-05, 0.1]
  platform:
    type: string
    default_value: "platform1"
    read_only: true
    description: "Platform namespace (cmd_vel, ee_compensation, frame id)"
  arms:
    type: string_array
    default_value: ["arm1", "arm2"]
    read_only: true
    description: "[left, right] arm namespaces (left: +y of the platform)"
  c_x:
    type: double
    default_value: 0.5
    description: "Gain c_x of (31) [1/s / 2]"
    validation:
      bounds<>: [0.0, 1000.0]
  c_y:
    type: double
    default_value: 0.5
    description: "Gain c_y of (31)"
    validation:
      bounds<>: [0.0, 1000.0]
  c_phi:
    type: double
    default_value: 0.5
    description: "Gain c_phi of (31)"
    validation:
      bounds<>: [0.0, 1000.0]
  d_x:
    type: double
    default_value: 0.8
    description: "Desired offset d_x of the platform behind the EE centre [m]"
    validation:
      bounds<>: [-10.0, 10.0]
  d_y:
    type: double
    default_value: 0.0
    description: "Desired offset d_y [m]"
    validation:
      bounds<>: [-10.0, 10.0]
  d_phi:
    type: double
    default_value: 0.0
    description: "Desired heading offset d_phi [rad]"
    validation:
      bounds<>: [-3.2, 3.2]
  max_linear_speed:
    type: double
    default_value: 0.5
    description: "Saturation of |(v_x, v_y)| [m/s]"
    validation:
      bounds<>: [0.0, 10.0]
  max_angular_speed:
    type: double
    default_value: 0.5
    description: "Saturation of |omega_z| [rad/s]"
    validation:
      bounds<>: [0.0, 10.0]
  stop:
    linear_deceleration:
      type: double
      default_value: 0.8
      read_only: true
      description: "Controlled stop (team STOPPED): deceleration bound of the platform's cmd_vel to zero [m/s^2]"
      validation:
        bounds<>: [0.001, 10.0]
    angular_deceleration:
      type: double
      default_value: 1.6
      read_only: true
      description: "Controlled stop: deceleration bound of omega_z [rad/s^2]"
      validation:
        bounds<>: [0.001, 20.0]
  silence_timeout:
    type: double
    default_value: 0.0
    read_only: true
    description: "Fail-safe: no /team/status (the supervisor's heartbeat) or no ee_pose of an arm for this wall time starts the controlled stop [s]; 0: the mode's bound (realtime 0.3 s, lockstep 5 s; coop_lockstep::liveness)"
    validation:
      bounds<>: [0.0, 3600.0]

# The parameters of object_trajectory_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
object_trajectory:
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
  kind:
    type: string
    default_value: "figure_eight"
    read_only: true
    description: "figure_eight | line | waypoints | arc | hold"
  figure_eight:
    diameter:
      type: double
      default_value: 0.5
      read_only: true
      description: "Circle diameter d [m]"
      validation:
        bounds<>: [0.001, 100.0]
    period:
      type: double
      default_value: 20.0
      read_only: true
      description: "Period T of one circle [s]"
      validation:
        bounds<>: [0.001, 100000.0]
    ramp:
      type: double
      default_value: 1.0
      read_only: true
      description: "Smooth start/stop ramp [s] (<= period)"
      validation:
        bounds<>: [0.0, 100000.0]
  line:
    direction:
      type: double_array
      default_value: [1.0, 0.0, 0.0]
      read_only: true
      description: "Direction of the line (world) [-]"
    length:
      type: double
      default_value: 0.5
      read_only: true
      description: "Length [m]"
      validation:
        bounds<>: [0.0, 1000.0]
    speed:
      type: double
      default_value: 0.05
      read_only: true
      description: "Cruise speed [m/s]"
      validation:
        bounds<>: [0.0, 10.0]
    accel:
      type: double
      default_value: 0.05
      read_only: true
      description: "Acceleration [m/s^2]"
      validation:
        bounds<>: [0.0, 100.0]
  waypoints:
    points:
      type: double_array
      default_value: [0.5, 0.0, 0.0, 0.5, 0.5, 0.0]
      read_only: true
      description: "Waypoints x y z ... flattened (world) [m]"
    speed:
      type: double
      default_value: 0.05
      read_only: true
      description: "Peak speed on each segment [m/s]"
      validation:
        bounds<>: [0.0, 10.0]
  arc:
    radius:
      type: double
      default_value: 1.0
      read_only: true
      description: "Rotating arc: turning radius, centre to the left of the start (angle > 0) [m]; 0 turns in place"
      validation:
        bounds<>: [0.0, 1000.0]
    angle:
      type: double
      default_value: 1.5707963267948966
      read_only: true
      description: "Rotating arc: turn angle about world z [rad] (> 0 counter-clockwise)"
      validation:
        bounds<>: [-12.6, 12.6]
    speed:
      type: double
      default_value: 0.05
      read_only: true
      description: "Rotating arc: speed bound of the object origin [m/s]"
      validation:
        bounds<>: [0.0, 10.0]
    accel:
      type: double
      default_value: 0.05
      read_only: true
      description: "Rotating arc: acceleration bound of the object origin [m/s^2]"
      validation:
        bounds<>: [0.0, 100.0]
    angular_speed:
      type: double
      default_value: 0.05
      read_only: true
      description: "Rotating arc: turn rate bound [rad/s]"
      validation:
        bounds<>: [0.0, 10.0]
    angular_accel:
      type: double
      default_value: 0.05
      read_only: true
      description: "Rotating arc: turn acceleration bound [rad/s^2]"
      validation:
        bounds<>: [0.0, 100.0]
  hold:
    duration:
      type: double
      default_value: 10.0
      read_only: true
      description: "Hold: time at rest at the start pose [s]"
      validation:
        bounds<>: [0.0, 100000.0]
  start:
    position:
      type: double_array
      default_value: [0.0, 0.0, 0.0]
      read_only: true
      description: "Object initial position (world) [m]"
  stop:
    linear_deceleration:
      type: double
      default_value: 0.8
      read_only: true
      description: "Controlled stop (STOPPED/HOLDING): deceleration bound of the object origin along its path [m/s^2]"
      validation:
        bounds<>: [0.001, 10.0]
    angular_deceleration:
      type: double
      default_value: 1.6
      read_only: true
      description: "Controlled stop: deceleration bound of the object's rotation [rad/s^2]"
      validation:
        bounds<>: [0.001, 20.0]
  silence_timeout:
    type: double
    default_value: 0.0
    read_only: true
    description: "Fail-safe: no /team/status (the supervisor's heartbeat) for this wall time while the trajectory runs starts the controlled stop [s]; 0: the mode's bound (realtime 0.3 s, lockstep 5 s; coop_lockstep::liveness)"
    validation:
      bounds<>: [0.0, 3600.0]
  arms:
    type: string_array
    default_value: []
    read_only: true
    description: "Arms that must be in the RUNNING team status (empty: no check)"

# The parameters of markers_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
markers:
  period:
    type: double
    default_value: 0.05
    read_only: true
    description: "Publish /team/markers at most once per this time of the node's clock (sim time with use_sim_time), and only when an input brought something new, s"
    validation:
      bounds<>: [0.001, 60.0]
  object:
    size:
      type: double_array
      default_value: [1.2, 0.8]
      read_only: true
      description: "Outline of the object frame (x, y), drawn around the object frame's origin, m: the paper's aluminium frame (section IV)"
      additional_constraints: "2 finite values > 0"
  line_width:
    type: double
    default_value: 0.01
    read_only: true
    description: "Width of the outline and path lines, m"
    validation:
      bounds<>: [0.0001, 1.0]
  force_scale:
    type: double
    default_value: 0.01
    read_only: true
    description: "Arrow length per newton of the internal force f_int,i (24), m/N (a display scale)"
    validation:
      bounds<>: [0.0, 10.0]
  force_color_max:
    type: double
    default_value: 40.0
    read_only: true
    description: "Internal force drawn red (green at 0 N, yellow at half), N; a display scale, by default the supervisor's default internal_force_limit"
    validation:
      bounds<>: [0.001, 1000000.0]
  arrow:
    shaft_diameter:
      type: double
      default_value: 0.015
      read_only: true
      description: "Shaft diameter of the internal force arrows, m"
      validation:
        bounds<>: [0.0001, 1.0]
    head_diameter:
      type: double
      default_value: 0.03
      read_only: true
      description: "Head diameter of the internal force arrows, m"
      validation:
        bounds<>: [0.0001, 1.0]
    head_length:
      type: double
      default_value: 0.04
      read_only: true
      description: "Head length of the internal force arrows, m (0: the viewer's default)"
      validation:
        bounds<>: [0.0, 1.0]
  path:
    min_spacing:
      type: double
      default_value: 0.005
      read_only: true
      description: "A new point of the desired or actual object path only after the object moved this far from the path's last point, m"
      validation:
        bounds<>: [0.0, 10.0]
    max_points:
      type: int
      default_value: 2000
      read_only: true
      description: "Points kept per path (the oldest dropped)"
      validation:
        bounds<>: [2, 1000000]
  status:
    height:
      type: double
      default_value: 0.08
      read_only: true
      description: "Height of the team status text (an upper-case letter), m"
      validation:
        bounds<>: [0.001, 10.0]
    offset:
      type: double
      default_value: 0.35
      read_only: true
      description: "The team status text this far above the object frame's origin, m"
      validation:
        bounds<>: [-10.0, 10.0]

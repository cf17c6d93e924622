# The parameters of arm_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
arm:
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
    description: "Sample time Ts [s] (same in every node)"
    validation:
      bounds<>: [1.0e-05, 0.1]
  arm_id:
    type: int
    default_value: 1
    read_only: true
    description: "1-based paper index i"
    validation:
      bounds<>: [1, 64]
  platform:
    type: string
    default_value: "platform1"
    read_only: true
    description: "Platform namespace: compensation from /{platform}/ee_compensation, ee_pose frame_id"
  urdf:
    type: string
    default_value: "urdf/robot1.urdf"
    read_only: true
    description: "Robot description file (URDF path)"
  root_link:
    type: string
    default_value: "base_link"
    read_only: true
    description: "Arm chain root (the platform frame)"
  tip_link:
    type: string
    default_value: "left_iiwa_ee"
    read_only: true
    description: "End-effector (grasp) link"
  sensor_link:
    type: string
    default_value: "left_iiwa_ft_sensor"
    read_only: true
    description: "F/T sensor link (frame of the wrench)"
  grasp:
    rho:
      type: double_array
      default_value: [0.39, -0.24, 0.0]
      description: "Estimated grasp point rho_i [m], object frame"
      additional_constraints: "3 finite values"
    eta:
      type: double_array
      default_value: [0.0, 0.0, 0.0, 1.0]
      description: "Estimated grasp orientation eta_i (w, x, y, z), end effector in the object frame"
      additional_constraints: "unit quaternion (norm within 1e-2 of 1)"
  n_arms:
    type: int
    default_value: 4
    description: "Number of arms holding the object (N of (25))"
    validation:
      bounds<>: [1, 64]
  object:
    mass:
      type: double
      default_value: 3.2
      description: "Object mass m_o [kg]"
      validation:
        bounds<>: [0.0, 1000.0]
  gravity_compensation:
    type: bool
    default_value: true
    description: "Subtract the object weight share f_i,g (section III-A)"
  impedance:
    mass:
      type: double_array
      default_value: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      description: "diag M_i of (28), (linear kg; angular kg m^2), arm root axes"
      additional_constraints: "6 values > 0; discrete impedance stable at ts"
    damping:
      type: double_array
      default_value: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      description: "diag D_i of (28), (N s/m; N m s/rad)"
      additional_constraints: "6 values >= 0; discrete impedance stable at ts"
    stiffness:
      type: double_array
      default_value: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      description: "diag K_i of (28), (N/m; N m/rad)"
      additional_constraints: "6 values > 0; discrete impedance stable at ts"
  ik:
    gain:
      type: double
      default_value: 50.0
      description: "CLIK task error gain K_p [1/s]"
      additional_constraints: "ik.gain * ts < 2"
      validation:
        bounds<>: [0.0, 100000.0]
    damping_max:
      type: double
      default_value: 0.05
      description: "Maximum damped-least-squares damping lambda_max"
      validation:
        bounds<>: [0.0, 10.0]
    sigma_threshold:
      type: double
      default_value: 0.05
      description: "Smallest singular value below which damping starts"
      validation:
        bounds<>: [1.0e-09, 10.0]
    nullspace_gain:
      type: double
      default_value: 0.5
      description: "Gain of the joint-range criterion in the null space"
      validation:
        bounds<>: [0.0, 1000.0]
  stale_timeout:
    type: double
    default_value: 0.1
    description: "Realtime: hold the last reference when the desired twist or the compensation is older than this [s of step time]"
    validation:
      bounds<>: [0.0, 3600.0]
  tool:
    mass:
      type: double
      default_value: 0.0
      description: "Mass between sensor and grasp counted in the wrench [kg], removed"
      validation:
        bounds<>: [0.0, 100.0]
    com:
      type: double_array
      default_value: [0.0, 0.0, 0.0]
      description: "Its centre of mass in the sensor frame [m]"
  tare:
    at_start:
      type: bool
      default_value: false
      read_only: true
      description: "Tare the wrist sensor on the first steps (coop_control::tare): zero = the tool weight and, held at rest, the object weight share; also takes away any internal force present then"
    samples:
      type: int
      default_value: 200
      read_only: true
      description: "Steps a tare averages (the ~/tare service and tare.at_start)"
      validation:
        bounds<>: [1, 100000]
    blend_time:
      type: double
      default_value: 0.5
      read_only: true
      description: "A new sensor offset replaces the old one linearly over this time, so the reference stays smooth [s]"
      validation:
        bounds<>: [0.0, 60.0]
  object_impedance:
    enabled:
      type: bool
      default_value: false
      description: "Issue 9: derive this arm's impedance (28) from the desired object impedance (M_o, D_o, K_o) and team.rho (coop_control::object_impedance); impedance.* are then ignored"
    mass:
      type: double_array
      default_value: [24.0, 24.0, 24.0, 3.632, 5.6504, 7.2824]
      description: "diag M_o (translational kg; rotational kg m^2), object frame at the centre of mass"
      additional_constraints: "6 finite values; rotational part above the grasp spread"
    damping:
      type: double_array
      default_value: [800.0, 800.0, 800.0, 94.4, 161.68, 216.08]
      description: "diag D_o (N s/m; N m s/rad)"
      additional_constraints: "6 finite values; rotational part at least the grasp spread"
    stiffness:
      type: double_array
      default_value: [800.0, 800.0, 800.0, 94.4, 161.68, 216.08]
      description: "diag K_o (N/m; N m/rad)"
      additional_constraints: "6 finite values; rotational part at least the grasp spread (paper grasp, 800 N/m: 176.08 N m/rad about z)"
    object_orientation:
      type: double_array
      default_value: [1.0, 0.0, 0.0, 0.0]
      description: "Orientation (w, x, y, z) of the object frame in this arm's root frame, the axes the arm impedance is expressed in (a 180 deg yaw leaves diagonal blocks unchanged)"
      additional_constraints: "unit quaternion (norm within 1e-2 of 1)"
    coupling_tolerance:
      type: double
      default_value: 1.0e-06
      description: "Relative translation-rotation coupling accepted when the share-weighted grasp centroid is off the centre of mass"
      validation:
        bounds<>: [0.0, 1.0]
  internal_force_feedback:
    enabled:
      type: bool
      default_value: false
      read_only: true
      description: "Integral action on the internal wrench (issue 9); needs /object/internal_wrench and team.rho"
    gain:
      type: double
      default_value: 2.0
      read_only: true
      description: "k_I [1/s]: inverse time constant of the internal-force decay"
      validation:
        bounds<>: [0.0, 100.0]
    max_translation:
      type: double
      default_value: 0.05
      read_only: true
      description: "Anti-windup clamp of the reference offset [m]"
      validation:
        bounds<>: [0.0, 1.0]
    max_rotation:
      type: double
      default_value: 0.1
      read_only: true
      description: "Anti-windup clamp of the reference rotation [rad]"
      validation:
        bounds<>: [0.0, 3.0]
  grasp_estimation:
    enabled:
      type: bool
      default_value: false
      read_only: true
      description: "Online estimation of this arm's grasp (issue 9); needs /object/internal_wrench and team.rho"
    orientation:
      type: bool
      default_value: true
      read_only: true
      description: "Estimate eta_i"
    position:
      type: bool
      default_value: true
      read_only: true
      description: "Estimate rho_i"
    gain_orientation:
      type: double
      default_value: 3.0
      read_only: true
      description: "gamma_eta [rad/J]"
      validation:
        bounds<>: [0.0, 10000.0]
    gain_position:
      type: double
      default_value: 3.0
      read_only: true
      description: "gamma_rho [m/(N rad)]"
      validation:
        bounds<>: [0.0, 10000.0]
    dead_zone_force:
      type: double
      default_value: 0.3
      read_only: true
      description: "Dead zone on the internal force error [N]"
      validation:
        bounds<>: [0.0, 100.0]
    dead_zone_torque:
      type: double
      default_value: 0.03
      read_only: true
      description: "Dead zone on the internal torque error [N m]"
      validation:
        bounds<>: [0.0, 100.0]
    washout_time_constant:
      type: double
      default_value: 0.0
      read_only: true
      description: "Washout (high-pass) time constant on the internal wrench error [s]: removes constant internal forces (grip squeeze, sag); 0: off"
      validation:
        bounds<>: [0.0, 1000.0]
    converged_tolerance_orientation:
      type: double
      default_value: 0.5
      read_only: true
      description: "Orientation resolution the motion must give before the estimate counts as converged [deg]"
      validation:
        bounds<>: [0.0, 180.0]
    converged_tolerance_position:
      type: double
      default_value: 0.01
      read_only: true
      description: "Grasp-point resolution the motion must give before the estimate counts as converged [m]"
      validation:
        bounds<>: [0.0, 10.0]
    max_angle:
      type: double
      default_value: 10.0
      read_only: true
      description: "Cone half-angle about the nominal eta [deg]"
      validation:
        bounds<>: [0.0, 179.0]
    max_distance:
      type: double
      default_value: 0.15
      read_only: true
      description: "Ball radius about the nominal rho [m]"
      validation:
        bounds<>: [0.0, 10.0]
    reference_arm:
      type: bool
      default_value: false
      read_only: true
      description: "Freeze this arm at its nominal grasp (the common mode is not observable)"
    reference_arm_id:
      type: int
      default_value: 0
      read_only: true
      description: "arm_id of the team's reference arm (the one with reference_arm), the same on every arm; 0: not named (a warning: with every arm estimating the estimates diverge)"
      validation:
        bounds<>: [0, 64]
    converged_time:
      type: double
      default_value: 2.0
      read_only: true
      description: "Excited time the update must stay small to count as converged [s]"
      validation:
        bounds<>: [0.0, 1000.0]
    publish_every:
      type: int
      default_value: 10
      read_only: true
      description: "Publish /{arm}/grasp_estimate every n steps"
      validation:
        bounds<>: [1, 100000]
  team:
    rho:
      type: double_array
      default_value: []
      read_only: true
      description: "Grasp points of every arm of the team, 3 per arm in arm_id order (object frame) [m]; needed by the options"
      additional_constraints: "3 x n_arms finite values"
  load_share:
    type: double_array
    default_value: []
    read_only: true
    description: "Capacity shares of the object load, one per arm in arm_id order (empty: equal, the paper's)"
    additional_constraints: "n_arms values >= 0, not all zero"

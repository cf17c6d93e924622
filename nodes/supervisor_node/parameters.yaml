# The parameters of supervisor_node: each written once (type, default, bounds, read-only, description), in the
# format of ros2_controllers' generate_parameter_library. `cargo run -p coop_param_schema -- --write`
# generates from this file the node's src/parameters_generated.rs (its declarations and typed Params),
# its role-default file under params/ and its table in the README; a test fails when one differs.
supervisor:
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
    description: "Step Ts, s (same in every node)"
    validation:
      bounds<>: [1.0e-05, 0.1]
  team:
    arms:
      type: string_array
      default_value: []
      read_only: true
      description: "Arm namespaces, in arm_id order (the team the supervisor watches)"
    platforms:
      type: string_array
      default_value: []
      read_only: true
      description: "Platform namespaces (their base coordinators' cmd_vel are watched)"
  recorder:
    node:
      type: string
      default_value: ""
      read_only: true
      description: "Lockstep: a recorder process over DDS to wait for (its fully qualified name, /recorder): the hardware holds step 0 until its <node>/status holds every step topic of the team from the first message; empty: wait for none"
    timeout:
      type: double
      default_value: 10.0
      read_only: true
      description: "Lockstep: wait at most this long (wall) for recorder.node, then start with a warning (its summary counts what the bag lacks), s"
      validation:
        bounds<>: [0.0, 3600.0]
  duration:
    type: double
    default_value: 0.0
    read_only: true
    description: "Task time after the start t_s at which the team is STOPPED with 'duration reached' (the hardware's /clock decides), s; 0 = forever"
    validation:
      bounds<>: [0.0, 10000000.0]
  start_delay:
    type: double
    default_value: 0.05
    read_only: true
    description: "Start time t_s of the trajectory after the RUNNING step, s (at least 20 steps)"
    validation:
      bounds<>: [0.0, 3600.0]
  stale_stop_timeout:
    type: double
    default_value: 0.0
    description: "Stop the team (controlled stop) when a node (an arm's references, a coordinator's cmd_vel, the trajectory, the hardware's /clock) is silent this long (wall), s; 0: the mode's bound (realtime 0.3 s, lockstep 5 s; coop_lockstep::liveness)"
    validation:
      bounds<>: [0.0, 3600.0]
  stop:
    linear_deceleration:
      type: double
      default_value: 0.8
      read_only: true
      description: "Realtime, during a stop: a base coordinator silent for the silence bound whose last cmd_vel was not zero is stood in for (the supervisor ramps that velocity to zero on its platform's cmd_vel, over the object's stop within this bound or longer if the platform's speed needs it, then publishes zero: the platform does not run on to the hardware's command timeout) [m/s^2]; the object trajectory's and the coordinators' stop.linear_deceleration (coop_control::controlled_stop)"
      validation:
        bounds<>: [0.001, 10.0]
    angular_deceleration:
      type: double
      default_value: 1.6
      read_only: true
      description: "Realtime: the stand-in's deceleration bound of omega_z and of the object's rotation [rad/s^2]; the object trajectory's and the coordinators' stop.angular_deceleration"
      validation:
        bounds<>: [0.001, 20.0]
  internal_force_limit:
    type: double
    default_value: 40.0
    description: "Stop the team when |f_int| (24) of the live internal wrench (/object/internal_wrench) exceeds this at any arm, N (0: off)"
    validation:
      bounds<>: [0.0, 1000000.0]
  internal_torque_limit:
    type: double
    default_value: 15.0
    description: "Stop the team when |mu_int| (24) exceeds this at any arm, N m (0: off)"
    validation:
      bounds<>: [0.0, 1000000.0]
  start_settling_time:
    type: double
    default_value: 0.5
    read_only: true
    description: "Realtime: the team starts (RUNNING) only after a window this long in which start_min_on_time_share of the cycles had every arm's reference on time, s (0: at the first references)"
    validation:
      bounds<>: [0.0, 60.0]
  start_min_on_time_share:
    type: double
    default_value: 0.9
    read_only: true
    description: "Realtime: share of a settling window's cycles with every reference on time that starts the team"
    validation:
      bounds<>: [0.0, 1.0]
  start_timeout:
    type: double
    default_value: 20.0
    read_only: true
    description: "Realtime: no settling window good enough within this wall time from the first references: refuse to start (STOPPED 'refused to start ...'), s"
    validation:
      bounds<>: [0.0, 3600.0]
  summary_file:
    type: string
    default_value: ""
    description: "JSON written at exit: every status change, the fault (reason, detection times), the start gate (empty: none)"

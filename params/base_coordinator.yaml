# Role defaults of every base_coordinator_node (paper (31)-(33), section IV-B: d_x = 0.80 m, d_y = 0,
# d_phi = 0). The paper does not print c_x, c_y, c_phi; c = 0.5 gives a 1 s platform time constant.
/**:
  ros__parameters:
    mode: lockstep
    ts: 0.001
    platform: platform1
    arms: [arm1, arm2]        # [left, right] arm namespaces
    c_x: 0.5
    c_y: 0.5
    c_phi: 0.5
    d_x: 0.80
    d_y: 0.0
    d_phi: 0.0
    max_linear_speed: 0.5     # [m/s]
    max_angular_speed: 0.5    # [rad/s]

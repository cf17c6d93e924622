# Role defaults of every arm_node (paper section IV-B; ARCHITECTURE.md, the experiment as data).
# Per-arm values (arm_id, platform, urdf and links, grasp estimate) belong in an experiment variant file
# (params/paper_*.yaml, sections /armI/arm); the defaults below are arm 1's (robot 1, left arm).
/**:
  ros__parameters:
    mode: lockstep            # lockstep | realtime (read-only)
    ts: 0.001                 # Ts [s], same in every node (read-only)
    arm_id: 1
    platform: platform1
    urdf: urdf/robot1.urdf
    root_link: base_link      # chain root = the platform frame: ee_pose and twists in platform axes
    tip_link: left_iiwa_ee
    sensor_link: left_iiwa_ft_sensor
    grasp:
      rho: [0.39, -0.24, 0.0] # estimated grasp point [m], object frame
      eta: [0.0, 0.0, 0.0, 1.0] # estimated grasp orientation (w, x, y, z)
    n_arms: 4
    object:
      mass: 3.2               # m_o [kg]
    gravity_compensation: true
    impedance:                # diag of M_i, D_i, K_i in (28), (linear; angular)
      mass: [6.0, 6.0, 6.0, 0.5, 0.5, 0.5]
      damping: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
      stiffness: [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
    ik:
      gain: 50.0              # CLIK K_p [1/s] (ik.gain * ts < 2)
      damping_max: 0.05
      sigma_threshold: 0.05
      nullspace_gain: 0.5     # joint-range criterion in the null space
    stale_timeout: 0.1        # realtime: hold when twist/compensation are older [s]
    tool:
      mass: 0.0
      com: [0.0, 0.0, 0.0]

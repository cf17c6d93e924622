# Role defaults of the object_trajectory_node: the paper's figure eight (section IV-B), two circles of
# diameter 0.5 m, 20 s each, from the origin, with 1 s smooth start/stop ramps (41 s in all).
/**:
  ros__parameters:
    mode: lockstep
    ts: 0.001
    kind: figure_eight        # figure_eight | line | waypoints
    figure_eight:
      diameter: 0.5
      period: 20.0
      ramp: 1.0
    line:
      direction: [1.0, 0.0, 0.0]
      length: 0.5
      speed: 0.05
      accel: 0.05
    waypoints:
      points: [0.5, 0.0, 0.0, 0.5, 0.5, 0.0]
      speed: 0.05
    start:
      position: [0.0, 0.0, 0.0]
    # arms: [arm1, arm2, arm3, arm4]  # arms that must be in the RUNNING team status (default: no check;
    #                                 # an empty YAML list has no type, so leave it out for none)

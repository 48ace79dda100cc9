# The paper's experiment on a real Festo Robotino (Sec. 4.2 and the authors' robot code,
# ../shared/reference-data/README.md): control period 0.2 s (5 Hz), the sliding-mode
# observer on odometry, wheel speed set points (rpm = K tau, clamp +-3600 rpm, 16:1
# gearbox). Used by bringup/robot_realtime.yaml (the `hardware` section: the bridge to the
# robot) and bringup/sim_realtime.yaml (the `plant` section: the wheel-speed simulator).
/**:
  ros__parameters:
    control_rate: 5.0         # Hz: the robot's 0.2 s control period
    duration: 60.0            # s
    time_mode: realtime       # the robot runs on the wall clock
    robot:
      mass: 11.2
      wheel_distance: 0.294
      beta_deg: 60.0
      wheel_radius: 0.051
      body_radius: 0.27

/**/trajectory:
  ros__parameters:
    type: circle
    circle:
      radius: 0.5
      angular_rate: 0.20943951023931953   # pi/15 rad/s: 0.105 m/s, 0.21 rad/s
      center: [0.0, 0.0]
      heading_offset: 1.5707963267948966

# The simulator standing in for the robot (sim_realtime.yaml).
/**/plant:
  ros__parameters:
    model: wheel_speed
    rate: 400.0
    wheel_speed:
      gear_ratio: 16.0
      motor_time_constant: 0.1
      max_motor_rpm: 3600.0
      load_friction: [0.5, 0.4, 1.2]
    initial_state: on_reference

# The bridge to the robot (robot_realtime.yaml): components/bridges/src/hardware_component.cpp.
/**/hardware:
  ros__parameters:
    type: robotino_rest
    initial_pose: on_reference    # the robot's pose at start is taken as the circle's start
                                  # (robot_realtime.yaml: odometry, with move_to_start)
    move_to_start:                # before step 0: drive onto the reference's start (odometry frame)
      enabled: false              # robot_realtime.yaml turns it on
      max_speed: 0.1              # m/s, every command (<= limits.max_linear_speed)
      max_rate: 0.3               # rad/s, every command (<= limits.max_angular_speed)
      max_accel: 0.2              # m/s^2, peak of the planned minimum-jerk path
      max_angular_accel: 0.6      # rad/s^2
      gain: 2.0                   # 1/s, proportional correction on odometry
      tolerance: 0.01             # m: step 0 starts once within this ...
      angle_tolerance: 0.02       # rad: ... and this of the reference's start
      timeout: 120.0              # s: not there by then -> stop, latch fault move_to_start
    command_timeout_periods: 1.5  # no fresh wheel command for 0.3 s -> zero velocity
    stale_warn_fraction: 0.25     # /diagnostics WARN while more of the last second's reads were stale
    robotino:
      address: 127.0.0.1          # the robot's address (its REST API on port 80)
      port: 80
      resend_rate: 20.0           # Hz: the robot stops by itself after 200 ms without a command
      poll_rate: 50.0             # Hz: odometry, bumper, distance sensors (a pose is <= 20 ms old)
      connect_timeout_ms: 100.0
      request_timeout_ms: 100.0   # the floor of the adaptive request timeout (docs/robot.md) ...
      request_timeout_max_ms: 1000.0  # ... and its ceiling
      min_pose_age: 0.3           # s: the tolerated age of a pose adapts to the link within these
      max_pose_age: 0.5
      max_consecutive_failures: 3  # failed calls in a row on one endpoint latch the communication fault ...
      link_loss_ms: 500.0         # ... when all were timeouts, only after this long without an answer on any endpoint
      endpoint_loss_ms: 2000.0    # ... or this long without one on that endpoint while the others answer
      backoff_min_ms: 50.0        # retries while the robot does not answer, doubling ...
      backoff_max_ms: 1000.0      # ... up to this
      use_bumper: true
      use_distance_sensors: true
      min_distance: 0.05          # m
      gear_ratio: 16.0
      max_motor_rpm: 3600.0
    limits:                       # conservative: the circle needs 0.105 m/s and 0.21 rad/s
      max_linear_speed: 0.3
      max_angular_speed: 1.0
      max_linear_accel: 0.5
      max_angular_accel: 2.0

/**/observer:
  ros__parameters:
    type: sliding_mode
    sliding_mode:
      mu: 5.0
      xi: 0.5
      filter_gain: 1.0
      substeps: 1

/**/controller:
  ros__parameters:
    type: intelligent
    inertia_scale: 1.1
    lambda: [1.0, 1.0, 1.0]
    rbf:
      gamma: [0.5, 0.5, 3.0]
      eta: [2.0, 2.0, 2.0]      # the study's 30-35 diverge with one Euler step of Eq. 24 per 0.2 s (README)
      weight_bound: [10.0, 10.0, 10.0]
      projection: true
    torque_to_speed:
      mode: gain
      gain: 1760.1
      clamp_rpm: 3600.0
    delay_compensation: none    # predict: the pose predicted over its age (docs/robot.md)

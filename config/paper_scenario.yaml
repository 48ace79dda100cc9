# The paper's numerical study (Sec. 4.1): the circle q_d = [r cos(at), -r sin(at), -(at + pi/2)],
# r = 0.5 m, a = pi/15 rad/s; RK4 plant at 400 Hz, controller at 10 Hz; friction
# Xi = diag(5, 4, 12); the controller's inertia 10 % off; lambda = 1; 7 neurons per network.
# ROS 2 params layout: every component of the graph reads its own section.
/**:
  ros__parameters:
    control_rate: 10.0        # Hz, controller, observer and trajectory (Sec. 4.1)
    duration: 60.0            # s
    robot:                    # Robotino (Sec. 4.1)
      mass: 11.2              # m_r, kg
      wheel_distance: 0.294   # l, m
      beta_deg: 60.0          # beta, deg
      wheel_radius: 0.051     # r, m
      body_radius: 0.27       # R_r, m

/**/trajectory:
  ros__parameters:
    type: circle
    circle:
      radius: 0.5
      angular_rate: 0.20943951023931953   # pi/15 rad/s
      center: [0.0, 0.0]
      heading_offset: 1.5707963267948966  # phi_d = -(a t + pi/2)

/**/plant:
  ros__parameters:
    model: torque             # torque (Eq. 17) | wheel_speed (the real Robotino's input)
    rate: 400.0               # Hz, RK4 (Sec. 4.1)
    friction:
      viscous: [5.0, 4.0, 12.0]   # Xi (Sec. 4.1): d = -Xi q_dot
      coulomb: [0.0, 0.0, 0.0]
    initial_state: on_reference   # q(0) = q_d(0), q_dot(0) = q_d_dot(0)

/**/observer:
  ros__parameters:
    type: ideal               # ideal (the paper's simulation) | sliding_mode (the robot)
    sliding_mode:
      mu: 5.0
      xi: 0.5
      filter_gain: 1.0
      substeps: 1

/**/controller:
  ros__parameters:
    type: intelligent         # intelligent | conventional (computed torque: d_hat = 0)
    inertia_scale: 1.1        # M_hat = 1.1 M (10 % error, Sec. 4.1); 0.9 is the other option
    lambda: [1.0, 1.0, 1.0]
    rbf:
      gamma: [0.5, 0.5, 3.0]
      eta: [30.0, 30.0, 35.0]
      weight_bound: [10.0, 10.0, 10.0]   # mu of Eq. 24: see docs/reproduction.md
      projection: true
    torque_to_speed:
      mode: gain              # gain (rpm = K tau, what the experiment applied) | filter
      gain: 1760.1            # rpm per torque unit
      clamp_rpm: 3600.0

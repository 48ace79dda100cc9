# The paper's numerical study (config/paper_scenario.yaml) with a PID controller in place of
# the paper's: the same robot, trajectory, plant and observer. Read alike by the built-in
# controller (controller.type: pid) and by the example component library my_pid
# (examples/pid_component), which reads the same keys.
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
    type: pid
    inertia_scale: 1.1        # M_hat = 1.1 M, as the paper's controller has it
    lambda: [1.0, 1.0, 1.0]   # s = e_dot + lambda e (Eq. 20): logged, not used by the PID law
    pid:
      kp: [1.0, 1.0, 1.0]
      ki: [0.5, 0.5, 0.5]
      kd: [2.0, 2.0, 2.0]
      integral_limit: [10.0, 10.0, 10.0]
      feedforward: true
    torque_to_speed:
      mode: gain
      gain: 1760.1
      clamp_rpm: 3600.0

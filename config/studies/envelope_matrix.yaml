# The robust variant's envelope (docs/study.md, section 6): the paper matrix's 5 trajectories x 10 conditions x 3 seeds, with the controllers
# computed torque (the reference of every criterion), the paper's law and intelligent_robust (450 runs).
# Reproduce all envelope studies and their report: /usr/bin/python3 tools/envelope_report.py
name: envelope_matrix
base: [../paper_scenario.yaml]
window: [30, 60]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_robust: [controller.type=intelligent_robust]
  trajectory:
    circle: []
    lemniscate: [trajectory.type=lemniscate]
    rounded_square: [trajectory.type=rounded_polygon, trajectory.rounded_polygon.sides=4]
    point_to_point: [trajectory.type=point_to_point]
    circle_sweep: [trajectory.type=circle_sweep]
  condition:
    nominal: []
    friction_0.5x: [plant.friction.scale=0.5]
    friction_2x: [plant.friction.scale=2.0]
    friction_3x: [plant.friction.scale=3.0]
    coulomb: ["plant.friction.coulomb=[0.5, 0.5, 1.0]", plant.friction.coulomb_smoothing=0.01]
    friction_step_45s: [plant.step_change.time=45, plant.step_change.friction_scale=2.0]
    payload_5kg_offset: [plant.payload.mass=5.0, "plant.payload.offset=[0.1, 0.0]"]
    pose_noise: ["observer.measurement.noise_std=[0.002, 0.002, 0.005]"]
    odometry_5hz_delay: [observer.measurement.rate=5, observer.measurement.delay=2]
    slip_0.8: [plant.slip=0.8]
  seed:
    s1: [observer.measurement.seed=1]
    s2: [observer.measurement.seed=2]
    s3: [observer.measurement.seed=3]

# Sensitivity to rounding: the intelligent controller over the paper matrix's trajectories and
# conditions, once as is and four times perturbed at the 12th digit (the start 1e-12 m off in x or
# y, or eta 1e-12 relative larger or smaller): 5 x 10 x 5 = 250 runs of 60 s. Smooth runs do not
# move; chattering runs move by tens of percent, as they do when exp/sin/cos change by an ulp.
# Reproduce: omni study config/studies/rounding.yaml; tools/study_tables.py out/study/rounding
name: rounding
base: [../paper_scenario.yaml]
window: [30, 60]
set: [controller.type=intelligent]
axes:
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
  perturbation:
    none: []
    x0_plus_1e-12: ["plant.initial.offset=[1e-12, 0, 0]"]
    y0_plus_1e-12: ["plant.initial.offset=[0, 1e-12, 0]"]
    eta_plus_1e-12: ["controller.rbf.eta=[30.00000000003, 30.00000000003, 35.000000000035]"]
    eta_minus_1e-12: ["controller.rbf.eta=[29.99999999997, 29.99999999997, 34.999999999965]"]

# The mechanism of the intelligent controller's chattering (docs/study.md, section 6): the cases
# where the paper's law chatters x changes of the network that test each explanation (centre
# neuron widths, even layout, weight bound, input range gamma, learning rate) and the robust
# variant: 9 x 10 = 90 runs.
# The window is the second half of each run (30-60 s, or 150-300 s for the 300 s cases).
# Reproduce: omni study config/studies/mechanism.yaml; tools/study_tables.py out/study/mechanism
name: mechanism
base: [../paper_scenario.yaml]
axes:
  case:
    paper: []
    fast_circle: [trajectory.circle.radius=0.8, trajectory.circle.angular_rate=0.3141592653589793]
    circle_sweep: [trajectory.type=circle_sweep]
    circle_sweep_3x: [trajectory.type=circle_sweep, plant.friction.scale=3.0]
    rate_5hz: [run.control_rate=5]
    rate_5hz_offset: [run.control_rate=5, "plant.initial.offset=[0.2, -0.1, 0.5]"]
    friction_2x_300s: [run.duration=300, plant.friction.scale=2.0]
    noisy_300s: [run.duration=300, "observer.measurement.noise_std=[0.002, 0.002, 0.005]"]
    sliding_mode_300s: [run.duration=300, observer.type=sliding_mode]
  network:
    paper: [controller.type=intelligent]
    centre_gamma_8: [controller.type=intelligent, controller.rbf.layout=custom, controller.rbf.neurons=7,
                     "controller.rbf.centres=[-0.5, -0.25, -0.125, 0, 0.125, 0.25, 0.5]",
                     "controller.rbf.widths=[0.3333333333333333, 0.2, 0.125, 0.125, 0.125, 0.2, 0.3333333333333333]"]
    centre_gamma_60: [controller.type=intelligent, controller.rbf.layout=custom, controller.rbf.neurons=7,
                      "controller.rbf.centres=[-0.5, -0.25, -0.125, 0, 0.125, 0.25, 0.5]",
                      "controller.rbf.widths=[0.3333333333333333, 0.2, 0.06666666666666667, 0.016666666666666666, 0.06666666666666667, 0.2, 0.3333333333333333]"]
    even_7: [controller.type=intelligent, controller.rbf.layout=even, controller.rbf.neurons=7]
    mu_30: [controller.type=intelligent, "controller.rbf.weight_bound=[30, 30, 30]"]
    mu_100: [controller.type=intelligent, "controller.rbf.weight_bound=[100, 100, 100]"]
    gamma_2x: [controller.type=intelligent, "controller.rbf.gamma=[1.0, 1.0, 6.0]"]
    gamma_4x: [controller.type=intelligent, "controller.rbf.gamma=[2.0, 2.0, 12.0]"]
    eta_10: [controller.type=intelligent, "controller.rbf.eta=[10, 10, 11.67]"]
    robust: [controller.type=intelligent_robust]

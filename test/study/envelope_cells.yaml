# Three cells of the robust variant's envelope for CI (test study.envelope_cells), each one where
# the paper's law chatters: 5 Hz control from the offset start, and 300 s with pose noise and with
# the sliding-mode observer. Computed torque is the reference of tools/envelope_report.py's criteria.
name: envelope_cells
base: [../../config/paper_scenario.yaml]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent_robust: [controller.type=intelligent_robust]
  case:
    rate_5hz_offset: [run.control_rate=5, "plant.initial.offset=[0.2, -0.1, 0.5]"]
    noisy_300s: [run.duration=300, "observer.measurement.noise_std=[0.002, 0.002, 0.005]"]
    sliding_mode_300s: [run.duration=300, observer.type=sliding_mode]

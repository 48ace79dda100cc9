# The robust variant's envelope (docs/study.md, section 6): long_friction.yaml's 300 s runs, 4 frictions x 3 observers, with the controllers
# computed torque (the reference of every criterion), the paper's law and intelligent_robust (36 runs).
# Reproduce all envelope studies and their report: /usr/bin/python3 tools/envelope_report.py
name: envelope_long
base: [../paper_scenario.yaml]
set: [run.duration=300]
window: [270, 300]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_robust: [controller.type=intelligent_robust]
  friction:
    "1x": []
    "2x": [plant.friction.scale=2.0]
    "2.5x": [plant.friction.scale=2.5]
    "3x": [plant.friction.scale=3.0]
  observer:
    ideal: []
    ideal_noisy: ["observer.measurement.noise_std=[0.002, 0.002, 0.005]"]
    sliding_mode: [observer.type=sliding_mode]

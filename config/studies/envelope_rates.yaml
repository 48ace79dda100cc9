# The robust variant's envelope (docs/study.md, section 6): control_rates.yaml's 5 rates x 2 starts x 4 learning rates, with the controllers
# computed torque (the reference of every criterion), the paper's law and intelligent_robust (120 runs).
# Reproduce all envelope studies and their report: /usr/bin/python3 tools/envelope_report.py
name: envelope_rates
base: [../paper_scenario.yaml]
window: [30, 60]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_robust: [controller.type=intelligent_robust]
  rate:
    5Hz: [run.control_rate=5]
    10Hz: []
    20Hz: [run.control_rate=20]
    50Hz: [run.control_rate=50]
    100Hz: [run.control_rate=100]
  start:
    on_reference: []
    offset: ["plant.initial.offset=[0.2, -0.1, 0.5]"]
  eta:
    paper: []
    eta_10: ["controller.rbf.eta=[10, 10, 11.67]"]
    eta_3: ["controller.rbf.eta=[3, 3, 3.5]"]
    eta_1: ["controller.rbf.eta=[1, 1, 1]"]

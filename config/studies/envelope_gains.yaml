# The robust variant's envelope (docs/study.md, section 6): gain_sweep.yaml's eta x neurons x weight bound x gamma x friction (the configured values the rule starts from), with the controllers
# computed torque (the reference of every criterion), the paper's law and intelligent_robust (1440 runs).
# Reproduce all envelope studies and their report: /usr/bin/python3 tools/envelope_report.py
name: envelope_gains
base: [../paper_scenario.yaml]
window: [30, 60]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_robust: [controller.type=intelligent_robust]
  eta:
    eta_1: ["controller.rbf.eta=[1, 1, 1]"]
    eta_3: ["controller.rbf.eta=[3, 3, 3.5]"]
    eta_10: ["controller.rbf.eta=[10, 10, 11.67]"]
    eta_paper: []
    eta_100: ["controller.rbf.eta=[100, 100, 116.7]"]
  neurons:
    paper_7: []
    even_3: [controller.rbf.layout=even, controller.rbf.neurons=3]
    even_7: [controller.rbf.layout=even, controller.rbf.neurons=7]
    even_15: [controller.rbf.layout=even, controller.rbf.neurons=15]
  weight_bound:
    mu_1: ["controller.rbf.weight_bound=[1, 1, 1]"]
    mu_3: ["controller.rbf.weight_bound=[3, 3, 3]"]
    mu_10: []
    no_projection: [controller.rbf.projection=false]
  gamma:
    gamma_0.5x: ["controller.rbf.gamma=[0.25, 0.25, 1.5]"]
    gamma_paper: []
    gamma_2x: ["controller.rbf.gamma=[1.0, 1.0, 6.0]"]
  friction:
    "1x": []
    "2x": [plant.friction.scale=2.0]

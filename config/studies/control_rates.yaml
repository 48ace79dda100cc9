# Controller rate 5..100 Hz (plant RK4 at 400 Hz), starting on and away from the reference, and
# the learning rate eta: the discrete adaptation gain dt eta ||psi||^2 per step.
# 4 x 5 x 2 x 4 = 160 runs of 60 s. Reproduce: omni study config/studies/control_rates.yaml
name: control_rates
base: [../paper_scenario.yaml]
window: [30, 60]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    pid: [controller.type=pid]
    smc: [controller.type=smc]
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

# 300 s runs at the higher friction scales: drift of the weights and the error over a long
# run, with and without projection. 4 x 4 x 3 = 48 runs, metrics over the last 30 s.
# Reproduce: omni study config/studies/long_friction.yaml
name: long_friction
base: [../paper_scenario.yaml]
set: [run.duration=300]
window: [270, 300]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_no_projection: [controller.type=intelligent, controller.rbf.projection=false]
    intelligent_eta_10: [controller.type=intelligent, "controller.rbf.eta=[10, 10, 11.67]"]
    intelligent_gamma_2x: [controller.type=intelligent, "controller.rbf.gamma=[1.0, 1.0, 6.0]"]
    smc: [controller.type=smc]
  friction:
    "1x": []
    "2x": [plant.friction.scale=2.0]
    "2.5x": [plant.friction.scale=2.5]
    "3x": [plant.friction.scale=3.0]
  observer:
    ideal: []
    ideal_noisy: ["observer.measurement.noise_std=[0.002, 0.002, 0.005]"]
    sliding_mode: [observer.type=sliding_mode]

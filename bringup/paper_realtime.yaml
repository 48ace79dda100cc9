# The paper's scenario on the wall clock (time_mode: realtime), each component in its own
# process. time_scale > 1 runs faster than real time (every component honours it).
#   omni launch bringup/paper_realtime.yaml --arg controller=conventional --arg time_scale=4 --log-dir out
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
  time_scale: {default: "1.0", description: sim seconds per wall second}
processes:
  - name: trajectory
    type: component
    plugin: trajectory
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.time_scale=$(arg time_scale)"]
  - name: plant
    type: component
    plugin: plant
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.time_scale=$(arg time_scale)"]
  - name: observer
    type: component
    plugin: observer
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.time_scale=$(arg time_scale)"]
  - name: controller
    type: component
    plugin: controller
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)", "*.time_mode=realtime", "*.time_scale=$(arg time_scale)"]

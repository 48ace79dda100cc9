# The paper's scenario (Sec. 4.1): each component in its own process.
#   omni launch bringup/paper_processes.yaml --arg controller=conventional --log-dir out
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
processes:
  - name: trajectory
    type: component
    plugin: trajectory
    namespace: $(arg namespace)
    parameters: [$(arg params)]
  - name: plant
    type: component
    plugin: plant
    namespace: $(arg namespace)
    parameters: [$(arg params)]
  - name: observer
    type: component
    plugin: observer
    namespace: $(arg namespace)
    parameters: [$(arg params)]
  - name: controller
    type: component
    plugin: controller
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)"]

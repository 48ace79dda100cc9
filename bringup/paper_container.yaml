# The paper's scenario (Sec. 4.1): the four components in one container process.
#   omni launch bringup/paper_container.yaml --arg controller=conventional --log-dir out
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
processes:
  - name: paper_graph
    type: container
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
      - plugin: controller

# bringup/paper_ros.yaml (the paper graph + ros_adapter) for the interop tests:
# the lockstep plant also waits for the test's /clock reader.
arguments:
  namespace: {default: /omni, description: the robot's namespace}
  clock_readers: {default: "2", description: "/clock readers the plant waits for before step 0"}
processes:
  - name: interop_ros_graph
    type: container
    namespace: $(arg namespace)
    parameters: [../../config/paper_scenario.yaml]
    overrides: ["plant.lockstep.min_clock_subscribers=$(arg clock_readers)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
      - plugin: controller
      - plugin: ros_adapter

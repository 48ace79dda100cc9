# The paper graph (bringup/paper_container.yaml) for the interop tests: the
# lockstep plant also waits for the test's /clock readers (trajectory + the
# test's readers), so an outside subscriber sees the run from step 0.
arguments:
  namespace: {default: /omni, description: the robot's namespace}
  clock_readers: {default: "4", description: "/clock readers the plant waits for before step 0"}
processes:
  - name: interop_graph
    type: container
    namespace: $(arg namespace)
    parameters: [../../config/paper_scenario.yaml]
    overrides: ["plant.lockstep.min_clock_subscribers=$(arg clock_readers)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
      - plugin: controller

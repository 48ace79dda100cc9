# The paper graph with the ros_adapter (bringup/paper_ros.yaml) for the Python tools' tests:
# lockstep by default, or on the wall clock with --arg mode=realtime (time_scale 10, 30 s of
# scenario: a run of about 3 s that the tools watch while it runs).
arguments:
  namespace: {default: /omni, description: the robot's namespace}
  clock_readers: {default: "2", description: "/clock readers the lockstep plant waits for before step 0"}
  mode: {default: lockstep, choices: [lockstep, realtime], description: time_mode of every component}
  duration: {default: "60.0", description: "scenario duration (s)"}
processes:
  - name: tools_graph
    type: container
    namespace: $(arg namespace)
    parameters: [../../config/paper_scenario.yaml]
    overrides: ["plant.lockstep.min_clock_subscribers=$(arg clock_readers)", "*.time_mode=$(arg mode)",
                "*.time_scale=10", "*.duration=$(arg duration)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
      - plugin: controller
      - plugin: ros_adapter

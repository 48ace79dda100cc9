# The main job: the paper's scenario with both controllers side by side, each robot in its
# own namespace and container (/conventional and /intelligent), logs conventional.log and
# intelligent.log in --log-dir. Two lockstep simulators in one DDS domain: each publishes
# its time on its own namespaced clock topic (clock_topic: clock), not on the global /clock.
arguments:
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
processes:
  - name: conventional
    type: container
    namespace: /conventional
    parameters: [$(arg params)]
    overrides: ["controller.type=conventional", "plant.clock_topic=clock", "trajectory.clock_topic=clock"]
    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}]
  - name: intelligent
    type: container
    namespace: /intelligent
    parameters: [$(arg params)]
    overrides: ["controller.type=intelligent", "plant.clock_topic=clock", "trajectory.clock_topic=clock"]
    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}]

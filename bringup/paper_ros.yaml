# The paper's scenario (bringup/paper_container.yaml) plus the ros_adapter, so
# RViz / Foxglove / ros2 topic see the robot in standard ROS 2 messages:
#   /<ns>/odom (nav_msgs/Odometry), /tf (<ns>/odom -> <ns>/base_link),
#   /<ns>/reference_path (nav_msgs/Path).
#   omni launch bringup/paper_ros.yaml --log-dir out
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
      - plugin: ros_adapter

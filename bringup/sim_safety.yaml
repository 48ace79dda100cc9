# The realtime graph of sim_realtime.yaml with a second commander: a teleop or safety node
# (plugin teleop) that drives the robot while geometry_msgs/Twist samples come on
# /<ns>/cmd_vel, over the controller, by the priorities of `commanders:`. A zero Twist is a
# safety stop: the robot brakes and stays stopped while they keep coming; `hold` after the
# last one the controller drives again. Commands from any other writer are foreign.
#   omni launch bringup/sim_safety.yaml --arg time_scale=4 --log-dir out
#   ros2 topic pub -r 10 /omni/cmd_vel geometry_msgs/msg/Twist "{}"      # stop the robot
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/robotino.yaml, description: robot parameter file}
  time_scale: {default: "1.0", description: sim seconds per wall second}
  duration: {default: "60", description: how long the run lasts (s)}
  hold: {default: "0.4", description: s the safety node keeps the robot after its last command}
commanders:
  - {process: controller, priority: 0}
  - {process: safety, priority: 10, hold: $(arg hold)}
processes:
  - name: graph
    type: container
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.time_scale=$(arg time_scale)", "*.duration=$(arg duration)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
  - name: controller
    type: component
    plugin: controller
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)", "*.time_mode=realtime", "*.time_scale=$(arg time_scale)",
                "*.duration=$(arg duration)"]
  - name: safety
    type: component
    plugin: teleop
    node: safety
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.time_scale=$(arg time_scale)", "*.duration=$(arg duration)"]

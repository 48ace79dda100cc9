# The paper's experiment graph on the wall clock with the wheel-speed simulator in place of
# the robot: the rehearsal for bringup/robot_realtime.yaml, which differs from this file
# only in the plant process (plugin and its parameters; a test checks that).
#   omni launch bringup/sim_realtime.yaml --arg controller=conventional --arg time_scale=4 --log-dir out
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/robotino.yaml, description: robot parameter file}
  time_scale: {default: "1.0", description: sim seconds per wall second (1 on a real robot)}
  robot: {default: 127.0.0.1, description: the robot's address (robot_realtime.yaml)}
  robot_port: {default: "80", description: the port of the robot's REST API (robot_realtime.yaml)}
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

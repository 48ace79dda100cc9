# The paper's experiment on a real Robotino: the graph of bringup/sim_realtime.yaml with the
# hardware bridge (plugin robot_bridge, Robotino REST API) in place of the simulator; the
# two files differ only in the plant process (a test checks that). Before the trajectory's
# clock starts, the bridge drives the robot slowly from where it stands onto the reference's
# start (move_to_start, parameters in the params file's hardware section).
#   omni launch bringup/robot_realtime.yaml --arg robot=192.168.0.10 --arg controller=intelligent --log-dir out
# Against the emulator (omni robotino-emulator --port 8080 --time-scale 4):
#   omni launch bringup/robot_realtime.yaml --arg robot_port=8080 --arg time_scale=4 --log-dir out
# Read README "Driving a real Robotino" before the first run.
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
    plugin: robot_bridge
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["hardware.robotino.address=$(arg robot)", "hardware.robotino.port=$(arg robot_port)",
                "hardware.move_to_start.enabled=true", "hardware.initial_pose=odometry",
                "*.time_mode=realtime", "*.time_scale=$(arg time_scale)"]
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

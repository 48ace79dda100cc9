# Drive the simulated robot by hand: the plant follows geometry_msgs/Twist on
# /<ns>/cmd_vel (REP 103 robot frame; e.g. ROS 2's teleop_twist_keyboard, or any node
# publishing Twist), on the wall clock, and stops by itself when no Twist has come for
# teleop.timeout (0.5 s). The observer and the ros_adapter publish /<ns>/odom and /tf,
# so RViz or Foxglove show where it goes. No controller: wheel commands are ignored.
#   omni launch bringup/sim_teleop.yaml [--arg model=wheel_speed] [--arg duration=3600]
#   ros2 run teleop_twist_keyboard teleop_twist_keyboard --ros-args -r cmd_vel:=/omni/cmd_vel
arguments:
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: robot and plant parameter file}
  model: {default: torque, choices: [torque, wheel_speed], description: the plant model}
  duration: {default: "600", description: how long the session lasts (s)}
processes:
  - name: teleop_sim
    type: container
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.duration=$(arg duration)", "plant.model=$(arg model)",
                "plant.teleop.enabled=true"]
    components:
      - plugin: plant
      - plugin: observer
      - plugin: ros_adapter

# The paper's scenario (Sec. 4.1) over three hosts that discover each other through Fast DDS
# Discovery Servers instead of multicast (README, "Several hosts"):
#   h1: trajectory + controller, h2: observer, h3: plant.
# On three machines, one launcher per machine (servers: fastdds discovery -i 0 / -i 1):
#   omni launch bringup/paper_hosts.yaml --host h1 --profile config/fastdds_hosts.xml \
#     --arg discovery_server="192.168.1.10:11811;192.168.1.11:11811" --log-dir out   # and h2, h3
# On one machine, with each host a Linux network namespace (what test/hosts does):
#   omni launch bringup/paper_hosts.yaml --profile config/fastdds_hosts.xml \
#     --arg h1=NS1 --arg h2=NS2 --arg h3=NS3 --arg discovery_server="10.77.0.1:11811;10.77.0.2:11812"
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
  discovery_server: {description: "ROS_DISCOVERY_SERVER of every host: ADDRESS:PORT;ADDRESS:PORT (position = server id)"}
  h1: {default: "", description: "network namespace of host h1 (empty: the launcher's)"}
  h2: {default: "", description: "network namespace of host h2 (empty: the launcher's)"}
  h3: {default: "", description: "network namespace of host h3 (empty: the launcher's)"}
  max_speed: {default: "0", description: "plant lockstep.max_speed (sim seconds per wall second, 0: as fast as it goes)"}
hosts:
  h1: {netns: $(arg h1), env: {ROS_DISCOVERY_SERVER: $(arg discovery_server)}}
  h2: {netns: $(arg h2), env: {ROS_DISCOVERY_SERVER: $(arg discovery_server)}}
  h3: {netns: $(arg h3), env: {ROS_DISCOVERY_SERVER: $(arg discovery_server)}}
processes:
  - name: trajectory
    host: h1
    type: component
    plugin: trajectory
    namespace: $(arg namespace)
    parameters: [$(arg params)]
  - name: controller
    host: h1
    type: component
    plugin: controller
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)"]
  - name: observer
    host: h2
    type: component
    plugin: observer
    namespace: $(arg namespace)
    parameters: [$(arg params)]
  - name: plant
    host: h3
    type: component
    plugin: plant
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["plant.lockstep.max_speed=$(arg max_speed)"]

# A fleet of N robots: robot i runs in namespace /robot_<i> with its own graph (trajectory,
# plant simulator, observer, controller), its own clock (/robot_<i>/clock, so the lockstep
# simulators never mix their ticks) and its own circle, offset by 1.5 m along x per robot
# (the paper's circle, r = 0.5 m, so neighbours keep 0.5 m apart).
#   omni launch bringup/fleet.yaml --arg robots=10 --log-dir out     # out/robot_<i>.log
arguments:
  robots: {default: "10", description: how many robots}
  controller: {default: intelligent, choices: [intelligent, conventional], description: every robot's controller}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
  time_mode: {default: lockstep, choices: [lockstep, realtime], description: lockstep or the wall clock}
  duration: {default: "60", description: seconds of robot time}
processes:
  - name: robot_$(index)
    repeat: $(arg robots)
    type: container
    namespace: /robot_$(index)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)", "plant.clock_topic=clock", "trajectory.clock_topic=clock",
                "trajectory.circle.center=[$(index 1.5), 0.0]", "*.time_mode=$(arg time_mode)", "*.duration=$(arg duration)"]
    components:
      - plugin: trajectory
      - plugin: plant
      - plugin: observer
      - plugin: controller

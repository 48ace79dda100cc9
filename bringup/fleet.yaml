# A fleet of N robots: robot i runs in namespace /robot_<i> with its own graph (trajectory,
# plant simulator, observer, controller), its own clock (/robot_<i>/clock, so the lockstep
# simulators never mix their ticks) and its own circle, offset by 1.5 m along x per robot
# (the paper's circle, r = 0.5 m, so neighbours keep 0.5 m apart). The line is 1.5 km long
# at 1000 robots, past the default input bound limits.max_position (1000 m: every pose of
# robot 667 and up would be dropped as out of bounds), so the fleet raises it to 100 km.
#   omni launch bringup/fleet.yaml --arg robots=10 --log-dir out                # out/robot_<i>.log
#   omni launch bringup/fleet.yaml --arg robots=100 --arg processes=2 ...       # 50 robots per process
# Layout (processes = K): the robots are dealt out in blocks over K container processes
# fleet_0 .. fleet_<K-1> (robots 0..N/K-1 in fleet_0, ...). Inside a process, a robot's four
# components talk intra-process and robots need no DDS discovery among themselves; only the
# K participants discover each other. processes=1 (the default): every robot in one container,
# one executor thread; processes=2 on a 2-core machine (one executor per core) keeps the most
# robots in realtime; processes=<robots> (one process per robot, each its own participant) is
# the layout before containers held several namespaces.
arguments:
  robots: {default: "10", description: how many robots}
  processes: {default: "1", description: "container processes the robots are spread over (1 .. robots)"}
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: every robot's controller}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
  time_mode: {default: lockstep, choices: [lockstep, realtime], description: lockstep or the wall clock}
  duration: {default: "60", description: seconds of robot time}
  time_scale: {default: "1.0", description: "realtime: sim seconds per wall second"}
  dds_writers:
    default: on_demand
    choices: [on_demand, eager]
    description: "when each publisher's DDS writer is created (OMNI_DDS_WRITERS): on_demand, once a reader in another process appears (co-located robots need none: start-up no longer grows with N^2), or eager"
processes:
  - name: fleet_$(index)
    repeat: $(arg processes)
    type: container
    env: {OMNI_DDS_WRITERS: $(arg dds_writers)}
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)", "plant.clock_topic=clock", "trajectory.clock_topic=clock",
                "*.time_mode=$(arg time_mode)", "*.time_scale=$(arg time_scale)", "*.duration=$(arg duration)", "*.limits.max_position=100000"]
    components:
      - repeat: $(arg robots)
        spread: blocks
        namespace: /robot_$(index)
        overrides: ["trajectory.circle.center=[$(index 1.5), 0.0]"]
        components:
          - plugin: trajectory
          - plugin: plant
          - plugin: observer
          - plugin: controller

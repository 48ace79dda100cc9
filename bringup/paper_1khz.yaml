# The paper's scenario on the wall clock at 1 kHz control (plant 4 kHz), across two processes:
# the simulator alone, and the trajectory, observer and controller in one container. Every
# thread of both processes (Fast DDS's receive and event threads carry the control path too)
# runs SCHED_FIFO where permitted (else a warning, and normal priority).
#   omni launch bringup/paper_1khz.yaml --arg duration=60 --log-dir out
# Deadline misses are printed at the end by each component ("... deadline misses").
arguments:
  controller: {default: intelligent, choices: [intelligent, intelligent_robust, conventional], description: the controller to run}
  namespace: {default: /omni, description: the robot's namespace}
  params: {default: ../config/paper_scenario.yaml, description: scenario parameter file}
  duration: {default: "60", description: robot seconds}
  rate: {default: "1000", description: control rate in Hz (the plant runs at 4x)}
  plant_rate: {default: "4000", description: plant rate in Hz}
  priority: {default: "80", description: SCHED_FIFO priority of every thread (1-99)}
processes:
  - name: plant
    type: component
    plugin: plant
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["*.time_mode=realtime", "*.control_rate=$(arg rate)", "plant.rate=$(arg plant_rate)",
                "*.duration=$(arg duration)"]
    scheduling: {fifo_priority: $(arg priority), threads: all}
  - name: control
    type: container
    namespace: $(arg namespace)
    parameters: [$(arg params)]
    overrides: ["controller.type=$(arg controller)", "*.time_mode=realtime", "*.control_rate=$(arg rate)",
                "*.duration=$(arg duration)"]
    scheduling: {fifo_priority: $(arg priority), threads: all}
    components:
      - plugin: trajectory
      - plugin: observer
      - plugin: controller

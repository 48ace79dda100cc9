# The robust variant's envelope (docs/study.md, section 6): the trajectory-speed grid, circle radius
# 0.3, 0.5, 0.8, 1.0 m x angular rate pi/30, pi/15, pi/10, pi/8 rad/s, with the controllers computed
# torque (the reference of every criterion), the paper's law and intelligent_robust (48 runs of 60 s).
# Reproduce all envelope studies and their report: /usr/bin/python3 tools/envelope_report.py
name: envelope_speed
base: [../paper_scenario.yaml]
window: [30, 60]
axes:
  controller:
    conventional: [controller.type=conventional]
    intelligent: [controller.type=intelligent]
    intelligent_robust: [controller.type=intelligent_robust]
  radius:
    r0.3: [trajectory.circle.radius=0.3]
    r0.5: []
    r0.8: [trajectory.circle.radius=0.8]
    r1.0: [trajectory.circle.radius=1.0]
  rate:
    pi_30: [trajectory.circle.angular_rate=0.10471975511965977]
    pi_15: []
    pi_10: [trajectory.circle.angular_rate=0.3141592653589793]
    pi_8: [trajectory.circle.angular_rate=0.39269908169744974]

"""omni-rbf Python tools: omni-topic, omni-echo, omni-monitor, omni-log.

Each tool uses rclpy when it is importable (a sourced ROS 2 workspace with the omni_msgs
package built from idl/omni_msgs), else the bundled native module omni_native (pybind11 over
the project's own middleware), and says which on stderr.
"""

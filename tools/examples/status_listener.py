#!/usr/bin/env python3
"""rclpy example: print the tracking error of /omni/controller_status.

Needs a ROS 2 workspace with omni_msgs built from idl/omni_msgs (colcon build
--packages-select omni_msgs) and sourced. Not run on the development machine
(no ROS 2 there); the same subscription is exercised through Cyclone DDS by
test/interop and through omni_native by tools.python.

  ros2 run / python3 status_listener.py [--ros-args -r __ns:=/omni]
"""
import rclpy
from rclpy.node import Node

from omni_msgs.msg import ControllerStatus


class StatusListener(Node):
    def __init__(self):
        super().__init__("omni_status_listener")
        # Default QoS (RELIABLE, depth 10) matches the graph's RELIABLE writers.
        self.create_subscription(ControllerStatus, "/omni/controller_status", self.on_status, 10)

    def on_status(self, msg):
        self.get_logger().info(f"seq {msg.seq} t {msg.t:.2f} s  e = {list(msg.q_err)}  d_hat = {list(msg.d_hat)}")


def main():
    rclpy.init()
    node = StatusListener()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""rclpy example: the distance the robot travelled, from the ros_adapter's
nav_msgs/Odometry (bringup/paper_ros.yaml). Standard messages only, so any ROS 2
install runs it without omni_msgs. Not run on the development machine (no ROS 2).
"""
import math

import rclpy
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data


class PathLength(Node):
    def __init__(self):
        super().__init__("omni_path_length")
        self.last = None
        self.length = 0.0
        # BEST_EFFORT (sensor data) also matches the graph's RELIABLE writer.
        self.create_subscription(Odometry, "/omni/odom", self.on_odom, qos_profile_sensor_data)

    def on_odom(self, msg):
        p = msg.pose.pose.position
        if self.last is not None:
            self.length += math.hypot(p.x - self.last[0], p.y - self.last[1])
        self.last = (p.x, p.y)
        self.get_logger().info(f"{msg.header.frame_id} -> {msg.child_frame_id}: travelled {self.length:.3f} m")


def main():
    rclpy.init()
    node = PathLength()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()

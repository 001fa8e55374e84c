"""The ROS layer of the suite: what the nodes and ROS tools share (rclpy and message types)."""

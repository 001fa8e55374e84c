"""The mission without ROS: configuration, closed loop, fleet, metrics."""

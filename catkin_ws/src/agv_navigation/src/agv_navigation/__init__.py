"""agv_navigation's Python side: steering laws without ROS (unit-tested), used by path_follower.py."""

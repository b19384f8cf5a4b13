"""Bag tooling of the workspace: test-bag generation, playback, recording and replay.

Plain Python on rosbags (there is no rosbag2 on machines without a ROS install); the player
and recorder use rclpy.
"""

"""launch_all's functional core: plain Python/numpy, no ROS imports (tested)."""

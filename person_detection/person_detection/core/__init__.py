"""person_detection's functional core: plain Python/numpy, no ROS imports (tested)."""

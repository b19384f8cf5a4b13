"""dec_common's functional core: plain Python/numpy, no ROS imports (tested)."""

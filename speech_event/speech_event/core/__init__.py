"""speech_event's functional core: plain Python/numpy, no ROS imports (tested)."""

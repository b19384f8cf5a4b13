"""Face and mutual gaze detection and localization (D4.2.2)."""

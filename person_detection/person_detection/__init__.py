"""Person detection and localization (D4.2.1)."""

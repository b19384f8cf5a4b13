"""Speech event (D4.3.2): speech recognition, speech localization and an audio recorder."""

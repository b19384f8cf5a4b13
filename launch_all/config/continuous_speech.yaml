# Overrides for unattended runs (the main job, regression, soak): speech_recognition
# publishes every transcription on /speech_event/text instead of waiting for action goals.
speech_recognition:
  ros__parameters:
    action_server: false

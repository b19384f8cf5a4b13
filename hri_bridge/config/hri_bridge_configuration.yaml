# hri_bridge_configuration.yaml: parameters of the ros4hri_bridge node; load with --ros-args --params-file hri_bridge_configuration.yaml.
# Mirrors the parameter table in the package; floats must be written with a decimal point.
ros4hri_bridge:
  ros__parameters:
    # Camera source: realsense or pepper subscribe to that camera's topics; any other value
    # reads the RealSense topic names from a replayed bag.
    camera: realsense
    # Colour image width in pixels, used to normalise the regions of interest until the
    # camera's colour CameraInfo has been received (it then takes precedence). Range 1 to
    # 10000.
    imageWidth: 640
    # Colour image height in pixels, as imageWidth. Range 1 to 10000.
    imageHeight: 480
    # Seconds a face, body, person or voice id may be absent from the detections before its
    # per-id topics are destroyed; it leaves the /tracked list at once. Range 0.0 to 60.0.
    lostIdGrace: 1.0
    # Locale written in each LiveSpeech (/humans/voices/<id>/speech): the language
    # speech_recognition transcribes (ISO 639-1, '_', ISO 3166-1 region); its 'language' field
    # gets the same as an IETF tag (en-US).
    speechLocale: en_US
    # Publish the face_<id> and gaze_<id> frames on /tf (tf2_msgs/TFMessage) where tf2_msgs is
    # installed; without it the frames are not published and a warning says so.
    publishTf: true
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true

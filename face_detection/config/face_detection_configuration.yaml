# face_detection_configuration.yaml: parameters of the face_detection node; load with --ros-args --params-file face_detection_configuration.yaml.
# Mirrors the parameter table in the package; floats must be written with a decimal point.
face_detection:
  ros__parameters:
    # Camera source: realsense or pepper subscribe to that camera's topics; any other value
    # reads the RealSense topic names from a replayed bag.
    camera: realsense
    # Subscribe to the compressed colour topic (and compressedDepth on RealSense).
    useCompressed: false
    # Log per-frame diagnostics and publish an annotated debug image.
    verboseMode: false
    # Seconds without images after which a warning is logged (never a shutdown). Range 0.1 to
    # 3600.0.
    imageTimeout: 5.0
    # Minimum face detector confidence (0-1) for a face to be kept. Range 0.0 to 1.0.
    sixdrepnetConfidence: 0.7
    # Largest |yaw|, |pitch| and |roll| in degrees for a face to count as mutual gaze. Range 0.0
    # to 90.0.
    sixdrepnetHeadposeAngle: 10.0
    # Associate faces with the person tracks on /personDetection/data; when false the node gives
    # faces ids of its own.
    requirePersonDetection: true
    # Seconds after which person detections are stale and no longer used. Range 0.0 to 3600.0.
    objectDetectionTimeout: 1.0

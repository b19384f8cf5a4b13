# person_detection_configuration.yaml: parameters of the person_detection node; load with --ros-args --params-file person_detection_configuration.yaml.
# Mirrors the parameter table in the package; floats must be written with a decimal point.
person_detection:
  ros__parameters:
    # Camera source: realsense or pepper subscribe to that camera's topics; any other value
    # reads the RealSense topic names from a replayed bag.
    camera: realsense
    # Subscribe to the compressed colour topic (and compressedDepth on RealSense).
    useCompressed: false
    # Seconds without images after which a warning is logged (never a shutdown). Range 0.1 to
    # 3600.0.
    imageTimeout: 5.0
    # Log per-frame diagnostics and publish /personDetection/debug and
    # /personDetection/depth_debug. Can be set at run time.
    verboseMode: false
    # Minimum detector confidence (0-1) for a detection to reach the tracker; those below
    # trackThreshold only keep existing tracks (BYTETrack's second association). Range 0.0 to
    # 1.0. Can be set at run time.
    confidenceThreshold: 0.1
    # COCO class names to detect and track, e.g. [person]; [all] for all 80. Can be set at run
    # time.
    targetClasses: [person]
    # BYTETrack activation threshold: minimum confidence for a detection to start a track or to
    # update one in the first association; weaker detections (from confidenceThreshold) only
    # keep a track in view. Range 0.0 to 1.0.
    trackThreshold: 0.3
    # Consecutive frames in which a new track must be matched (by detections from
    # trackThreshold up) before it gets an id and is published; one miss ends it, so a false
    # detection in a frame or two never becomes a track. 1: at once. Tracks born in the first
    # frame are confirmed there (BYTETrack). Range 1 to 30.
    trackConfirmationFrames: 3
    # Frames a track may stay unmatched before it is removed, counted at 30 fps (BYTETrack's
    # convention): trackBuffer x frameRate / 30 camera frames. Range 1 to 10000.
    trackBuffer: 30
    # Minimum IoU between a track's predicted box and a detection for BYTETrack to match them
    # (first association; among such pairs it prefers IoU x confidence). Range 0.0 to 1.0.
    matchThreshold: 0.2
    # Expected camera frame rate in fps; scales trackBuffer. 0: the camera's own (15 for
    # realsense, 10 for pepper, as their drivers publish). Range 0 to 240.
    frameRate: 0
    # Detector model: a file name in the package models/ folder or an absolute path.
    # person_detection_nanodet_m_384x512.onnx (embedded default, COCO-80, the camera's 4:3),
    # person_detection_nanodet_m.onnx (the same at 416x416) or the deliverable
    # person_detection_yolov11m.onnx (Ultralytics YOLO layout).
    modelFile: person_detection_nanodet_m_384x512.onnx
    # Run the detector on one camera frame in N. On the frames between, the tracks move on
    # their predicted course (the tracker's Kalman filter) and are published at their predicted
    # boxes with their last confidence; a new person gets an id up to N - 1 frames later. 2
    # halves the detector's cost, so that both vision nodes keep up with 15 fps on 2 cores; 1:
    # every frame (a GPU, or cores to spare). Range 1 to 10. Can be set at run time.
    detectionInterval: 2
    # IoU above which non-maximum suppression merges two boxes of one class. Range 0.05 to 1.0.
    # Can be set at run time.
    nmsThreshold: 0.45
    # ONNX Runtime intra-op threads; 0 lets ONNX Runtime choose (one per core). 1: both vision
    # nodes together keep up with 15 fps on 2 cores. Range 0 to 64.
    inferenceThreads: 1
    # Where the ONNX models run: cpu; cuda or tensorrt (an NVIDIA GPU, with onnxruntime-gpu);
    # auto: cuda when onnxruntime can use it, else cpu. One of: cpu, cuda, tensorrt, auto.
    inferenceDevice: auto
    # When inferenceDevice cuda or tensorrt cannot be had: true runs on the next provider (the
    # CPU at last) after a warning; false fails at start-up.
    allowDeviceFallback: true
    # Configure and activate the node at start-up, as a plain node starts. false: it waits
    # unconfigured for a lifecycle manager or `ros2 lifecycle set <node> configure`, then
    # `activate`.
    autostart: true

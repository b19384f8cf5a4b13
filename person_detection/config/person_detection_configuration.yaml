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
    # BYTETrack activation threshold: minimum confidence for the first association (a new track
    # needs 0.1 more). Range 0.0 to 1.0.
    trackThreshold: 0.4
    # Frames a track may stay unmatched before it is removed. Range 1 to 10000.
    trackBuffer: 30
    # Minimum IoU between a track's predicted box and a detection for BYTETrack to match them
    # (first association: IoU x confidence). Range 0.0 to 1.0.
    matchThreshold: 0.2
    # Expected camera frame rate in fps; scales the track buffer. Range 1 to 240.
    frameRate: 15
    # Detector model: a file name in the package models/ folder or an absolute path.
    # person_detection_nanodet_m.onnx (embedded default, COCO-80) or the deliverable
    # person_detection_yolov11m.onnx (Ultralytics YOLO layout).
    modelFile: person_detection_nanodet_m.onnx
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

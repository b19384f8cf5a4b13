# face_detection_configuration.yaml: parameters of the face_detection node; load with --ros-args --params-file face_detection_configuration.yaml.
# Mirrors the parameter table in the package; floats must be written with a decimal point.
face_detection:
  ros__parameters:
    # Camera source: realsense or pepper subscribe to that camera's topics; any other value
    # reads the RealSense topic names from a replayed bag.
    camera: realsense
    # Subscribe to the compressed colour topic (and compressedDepth on RealSense).
    useCompressed: false
    # Log per-frame diagnostics and publish an annotated debug image on /faceDetection/debug.
    # Can be set at run time.
    verboseMode: false
    # Seconds without images after which a warning is logged (never a shutdown). Range 0.1 to
    # 3600.0.
    imageTimeout: 5.0
    # Minimum face detector confidence (0-1) for a face to be kept. Range 0.0 to 1.0. Can be
    # set at run time.
    sixdrepnetConfidence: 0.5
    # Largest |yaw|, |pitch| and |roll| in degrees for a face to count as mutual gaze. Range
    # 0.0 to 90.0. Can be set at run time.
    sixdrepnetHeadposeAngle: 10.0
    # Associate faces with the person tracks on /personDetection/data; when false the node
    # gives faces ids of its own.
    requirePersonDetection: true
    # Seconds after which person detections are stale and no longer used; also the longest a
    # frame waits for the person answer of its own stamp. Range 0.0 to 3600.0. Can be set at
    # run time.
    objectDetectionTimeout: 1.0
    # Where the face detector looks: persons reads only the top of each person box of the
    # frame's /personDetection/data answer and around the faces of the frame before (a fraction
    # of the cost; a face whose person is not detected is not found), and the whole frame when
    # the frame has no person answer; frame reads the whole frame always. persons needs
    # requirePersonDetection. One of: persons, frame. Can be set at run time.
    faceSearchArea: persons
    # Face detector: a file name in the package models/ folder or an absolute path.
    # face_detection_centerface.onnx (provisioned default) or the deliverable
    # face_detection_goldYOLO.onnx; the file's layout picks the code.
    faceDetectorModel: face_detection_centerface.onnx
    # Head-pose model for every face: a file name in the package models/ folder or an absolute
    # path. face_detection_face_mesh.onnx (provisioned default), face_detection_whenet.onnx
    # (provisioned) or the deliverable face_detection_sixdrepnet360.onnx; the file's layout
    # picks the code.
    headPoseModel: face_detection_face_mesh.onnx
    # Head-pose model that reads again the faces headPoseModel reads turned by
    # turnedHeadPoseYaw or more, or cannot read (WHENet, the provisioned default, covers the
    # full circle of yaw); a file as for headPoseModel, or empty for none.
    turnedHeadPoseModel: face_detection_whenet.onnx
    # |yaw| in degrees from which headPoseModel's reading of a face is replaced by
    # turnedHeadPoseModel's. Range 0.0 to 180.0.
    turnedHeadPoseYaw: 20.0
    # Average a face's head pose with the one read on its mirror image (WHENet and
    # SixDRepNet360, not the face mesh), for the faces they read at headPoseMirrorYaw or more:
    # twice their cost on those faces.
    headPoseMirrorPass: true
    # |yaw| in degrees from which the mirror pass reads a face again, mirrored (where it pays
    # most); 0: every face, its mirror image in the same call. Range 0.0 to 180.0.
    headPoseMirrorYaw: 60.0
    # ONNX Runtime intra-op threads per model; 0 lets ONNX Runtime choose (one per core). 1:
    # both vision nodes together keep up with 15 fps on 2 cores. Range 0 to 64.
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

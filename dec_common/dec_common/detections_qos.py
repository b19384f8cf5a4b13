"""The QoS of /personDetection/data and /faceDetection/data, for their publishers and for the
subscriptions that must not lose the first answers (face_detection, ros4hri_bridge).

Transient local: a subscriber that matches late (face_detection while DDS discovery is still
going on, a tool started afterwards) still gets the last answers, so the first camera frames
are not left without their person tracks. A volatile subscriber (any downstream node with the
default QoS) matches it as before.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# about 2 s of answers at 15 fps
DETECTIONS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=30,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)

"""The QoS of the audio subscriptions: the sensor-data profile with a deeper history.

Best effort and volatile like `qos_profile_sensor_data`, so they match any audio publisher;
its history of 5 messages (0.4 s of Pepper audio) is deepened, so that a short stall of the
node's executor or a burst from the driver is absorbed instead of cutting the stream.
"""

from rclpy.qos import QoSProfile, qos_profile_sensor_data


def audio_subscription_qos(depth: int) -> QoSProfile:
    sensor = qos_profile_sensor_data
    return QoSProfile(history=sensor.history, depth=max(depth, sensor.depth),
                      reliability=sensor.reliability, durability=sensor.durability)

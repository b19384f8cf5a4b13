"""The camera parameters of the vision nodes (spec Tables 2 and 5), declared by both."""

from dec_common.core.parameter_spec import ParameterSpec

CAMERA_PARAMETER = ParameterSpec(
    'camera', 'realsense',
    'Camera source: realsense or pepper subscribe to that camera\'s topics; any other value '
    'reads the RealSense topic names from a replayed bag.')
USE_COMPRESSED_PARAMETER = ParameterSpec(
    'useCompressed', False,
    'Subscribe to the compressed colour topic (and compressedDepth on RealSense).')
IMAGE_TIMEOUT_PARAMETER = ParameterSpec(
    'imageTimeout', 5.0,
    'Seconds without images after which a warning is logged (never a shutdown).',
    minimum=0.1, maximum=3600.0)

# Frames per second of each camera as the stack's driver launch or the robot gives them: the
# RealSense profile 640x480x15 (core/drivers.py); naoqi_driver's boot_config.json, 10 fps for
# Pepper's front and depth cameras. Bags are taken as RealSense recordings.
CAMERA_FRAME_RATES = {'realsense': 15, 'pepper': 10}


def camera_frame_rate(camera: str, frame_rate: int = 0) -> int:
    """`frame_rate`, or the camera's own when it is 0."""
    return frame_rate or CAMERA_FRAME_RATES.get(camera, CAMERA_FRAME_RATES['realsense'])

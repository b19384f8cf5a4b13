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

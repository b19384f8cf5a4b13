"""numpy <-> sensor_msgs image payloads, without cv_bridge (absent where ROS comes from pip).

Pure functions on message fields: colour comes out as BGR uint8 [H, W, 3], depth as float32
metres [H, W] (0 where the camera has no reading). Anything unusable raises ImageFormatError
with a message that names the problem, for a throttled warning.
"""

import array
import struct

import cv2
import numpy as np

_COLOR_CHANNELS = {'bgr8': 3, 'rgb8': 3, 'bgra8': 4, 'rgba8': 4, 'mono8': 1}
_DEPTH_TYPES = {'16UC1': np.uint16, 'mono16': np.uint16, '32FC1': np.float32}
# compressed_depth_image_transport prefixes the PNG with int32 format + float32 depthParam[2]
COMPRESSED_DEPTH_HEADER = struct.Struct('<iff')


class ImageFormatError(ValueError):
    """An image that cannot be used; the message says why."""


def _pixels(encoding, height, width, step, data, channels, dtype) -> np.ndarray:
    """The pixels as [H, W, C], a read-only view of `data` where its rows are contiguous."""
    if height <= 0 or width <= 0:
        raise ImageFormatError(f'empty {encoding} image ({width}x{height})')
    itemsize = np.dtype(dtype).itemsize
    row_bytes = width * channels * itemsize
    if step < row_bytes:
        raise ImageFormatError(f'{encoding} image step {step} is less than a row ({row_bytes})')
    buffer = np.frombuffer(memoryview(data), dtype=np.uint8)
    if buffer.size < step * height:
        raise ImageFormatError(f'{encoding} image {width}x{height} needs {step * height} bytes, '
                               f'got {buffer.size} (truncated?)')
    if step == row_bytes:
        # no copy: every decoder below makes its output in one pass from this view
        return buffer[:step * height].view(dtype).reshape(height, width, channels)
    rows = buffer[:step * height].reshape(height, step)[:, :row_bytes]
    return rows.copy().view(dtype).reshape(height, width, channels)


def decode_color(encoding: str, height: int, width: int, step: int, data) -> np.ndarray:
    """A sensor_msgs/Image colour payload as BGR uint8."""
    channels = _COLOR_CHANNELS.get(encoding)
    if channels is None:
        raise ImageFormatError(f"colour image encoding '{encoding}' is not supported "
                               f"(use one of {', '.join(_COLOR_CHANNELS)})")
    pixels = _pixels(encoding, height, width, step, data, channels, np.uint8)
    conversion = {'rgb8': cv2.COLOR_RGB2BGR, 'bgra8': cv2.COLOR_BGRA2BGR,
                  'rgba8': cv2.COLOR_RGBA2BGR, 'mono8': cv2.COLOR_GRAY2BGR}.get(encoding)
    return cv2.cvtColor(pixels, conversion) if conversion is not None else pixels.copy()


def decode_depth(encoding: str, height: int, width: int, step: int, data,
                 is_bigendian: bool = False) -> np.ndarray:
    """A sensor_msgs/Image depth payload (16UC1 mm or 32FC1 m) as float32 metres."""
    dtype = _DEPTH_TYPES.get(encoding)
    if dtype is None:
        raise ImageFormatError(f"depth image encoding '{encoding}' is not supported "
                               f"(use 16UC1 in millimetres or 32FC1 in metres)")
    pixels = _pixels(encoding, height, width, step, data, 1, dtype)[:, :, 0]
    if is_bigendian:
        pixels = pixels.byteswap()
    return _to_metres(pixels)


def _to_metres(pixels: np.ndarray) -> np.ndarray:
    if pixels.dtype == np.uint16:
        return np.multiply(pixels, np.float32(0.001), dtype=np.float32)
    metres = pixels.astype(np.float32)   # a copy, also of a float32 view
    metres[~np.isfinite(metres) | (metres < 0)] = 0.0
    return metres


def decode_compressed_color(fmt: str, data) -> np.ndarray:
    """A sensor_msgs/CompressedImage (JPEG or PNG) as BGR uint8."""
    buffer = np.frombuffer(memoryview(data), dtype=np.uint8)
    if buffer.size == 0:
        raise ImageFormatError('empty compressed colour image')
    image = cv2.imdecode(buffer, cv2.IMREAD_COLOR)
    if image is None:
        raise ImageFormatError(f"compressed colour image ('{fmt}', {buffer.size} bytes) does "
                               f"not decode (corrupt?)")
    return image


def decode_compressed_depth(fmt: str, data) -> np.ndarray:
    """A compressedDepth CompressedImage (header + 16-bit PNG) as float32 metres."""
    if 'compressedDepth' not in fmt or not fmt.startswith(('16UC1', 'mono16')):
        raise ImageFormatError(f"compressed depth format '{fmt}' is not supported (expected "
                               f"'16UC1; compressedDepth png')")
    buffer = np.frombuffer(memoryview(data), dtype=np.uint8)
    if buffer.size <= COMPRESSED_DEPTH_HEADER.size:
        raise ImageFormatError(f'compressed depth image of {buffer.size} bytes is too short')
    pixels = cv2.imdecode(buffer[COMPRESSED_DEPTH_HEADER.size:], cv2.IMREAD_UNCHANGED)
    if pixels is None or pixels.dtype != np.uint16 or pixels.ndim != 2:
        raise ImageFormatError(f'compressed depth image ({buffer.size} bytes) does not decode '
                               f'to a 16-bit single-channel PNG (corrupt?)')
    return _to_metres(pixels)


def message_bytes(buffer) -> array.array:
    """Bytes for a uint8[] message field (Image.data, CompressedImage.data).

    Humble's generated code checks every element of a list or bytes assigned to such a field
    (about 50 ms for a 640x480 colour image); an array.array('B') it takes as it is.
    """
    view = memoryview(buffer)
    if not view.c_contiguous:
        view = memoryview(view.tobytes())
    data = array.array('B')
    data.frombytes(view.cast('B'))   # one copy; array.array('B', view) would iterate
    return data


def bgr8_payload(image: np.ndarray):
    """(encoding, height, width, step, data) of a BGR uint8 image, for a debug Image."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    height, width = image.shape[:2]
    return 'bgr8', height, width, width * 3, message_bytes(image)

"""Small bags written directly with rosbags, for tests of the bag tooling itself."""

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from dec_bags.typestore import typestore

START_NS = 1_700_000_000 * 10**9


def write_image_bag(path, frames=20, period_ns=66_666_667, size=(48, 64)):
    """A bag of `frames` rgb8 images on /camera/color/image_raw, pixel value = frame index."""
    store = typestore()
    types = store.types
    height, width = size
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/camera/color/image_raw', 'sensor_msgs/msg/Image',
                                           typestore=store)
        for index in range(frames):
            stamp = START_NS + index * period_ns
            header = types['std_msgs/msg/Header'](
                stamp=types['builtin_interfaces/msg/Time'](sec=stamp // 10**9,
                                                           nanosec=stamp % 10**9),
                frame_id='camera_color_optical_frame')
            image = types['sensor_msgs/msg/Image'](
                header=header, height=height, width=width, encoding='rgb8', is_bigendian=0,
                step=width * 3, data=np.full(height * width * 3, index, np.uint8))
            writer.write(connection, stamp, store.serialize_cdr(image, 'sensor_msgs/msg/Image'))
    return [START_NS + i * period_ns for i in range(frames)]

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


def _header(types, stamp, frame_id='camera_color_optical_frame'):
    return types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=stamp // 10**9, nanosec=stamp % 10**9),
        frame_id=frame_id)


def write_rgbd_bag(path, frames, period_ns=66_666_667, camera_info=None):
    """A RealSense-named bag from `frames`: dicts with 'color' and 'depth' entries, each
    either a sensor_msgs/Image field dict (encoding, height, width, step, data) or, with a
    'format' key, a CompressedImage field dict. Returns the colour stamps."""
    store = typestore()
    types = store.types
    stamps = []
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}

        def write(topic, msgtype, msg, stamp):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], stamp, store.serialize_cdr(msg, msgtype))
        for index, frame in enumerate(frames):
            stamp = START_NS + index * period_ns
            stamps.append(stamp)
            if camera_info is not None:
                info = types['sensor_msgs/msg/CameraInfo'](
                    header=_header(types, stamp), height=480, width=640,
                    distortion_model='plumb_bob', d=np.zeros(5), k=np.array(camera_info),
                    r=np.eye(3).ravel(), p=np.zeros(12), binning_x=0, binning_y=0,
                    roi=types['sensor_msgs/msg/RegionOfInterest'](
                        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
                write('/camera/color/camera_info', 'sensor_msgs/msg/CameraInfo', info, stamp)
            for key, topic in (('depth', '/camera/aligned_depth_to_color/image_raw'),
                               ('color', '/camera/color/image_raw')):
                fields = dict(frame[key])
                if 'format' in fields:
                    msgtype = 'sensor_msgs/msg/CompressedImage'
                    topic += '/compressedDepth' if key == 'depth' else '/compressed'
                    msg = types[msgtype](header=_header(types, stamp), format=fields['format'],
                                         data=np.frombuffer(fields['data'], np.uint8))
                else:
                    msgtype = 'sensor_msgs/msg/Image'
                    msg = types[msgtype](header=_header(types, stamp), is_bigendian=0,
                                         encoding=fields['encoding'], height=fields['height'],
                                         width=fields['width'], step=fields['step'],
                                         data=np.frombuffer(fields['data'], np.uint8))
                write(topic, msgtype, msg, stamp + (1000 if key == 'color' else 0))
    return stamps


def image_fields(pixels, encoding):
    """Image field dict for a numpy array (H x W [x C])."""
    pixels = np.ascontiguousarray(pixels)
    height, width = pixels.shape[:2]
    return {'encoding': encoding, 'height': height, 'width': width,
            'step': pixels.strides[0], 'data': pixels.tobytes()}

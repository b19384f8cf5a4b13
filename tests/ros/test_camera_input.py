"""The shared camera input's pure parts: decoding, checks, pairing, newest-frame worker, depth."""

import math
import threading

import cv2
import numpy as np
import pytest

from conftest import wait_for
from dec_bags.camera_feed import CameraFeed
from dec_common.camera_input import RgbdInput, camera_topics
from dec_common.core.startup_error import StartupError
from dec_common.core.depth_sampling import Intrinsics, roi_depth
from dec_common.core.image_codec import (COMPRESSED_DEPTH_HEADER, ImageFormatError,
                                    decode_color, decode_compressed_color,
                                    decode_compressed_depth, decode_depth, message_bytes)
from dec_common.core.latest_worker import LatestWorker
from dec_common.core.rgbd_pairing import DepthWatch, RgbdPairer

RGB = np.random.default_rng(0).integers(0, 255, (4, 5, 3), dtype=np.uint8)


@pytest.mark.parametrize('encoding, pixels', [
    ('rgb8', RGB), ('bgr8', RGB[:, :, ::-1]), ('rgba8', np.dstack([RGB, np.full((4, 5), 9)])),
])
def test_colour_encodings_come_out_as_bgr(encoding, pixels):
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    bgr = decode_color(encoding, 4, 5, pixels.shape[1] * pixels.shape[2], pixels.tobytes())
    assert np.array_equal(bgr, RGB[:, :, ::-1])


def test_row_padding_is_skipped():
    padded = np.zeros((4, 5 * 3 + 1), np.uint8)
    padded[:, :15] = RGB.reshape(4, 15)
    assert np.array_equal(decode_color('rgb8', 4, 5, 16, padded.tobytes()), RGB[:, :, ::-1])


@pytest.mark.parametrize('encoding, height, width, step, size, message', [
    ('yuv422', 4, 5, 10, 40, "encoding 'yuv422' is not supported"),
    ('rgb8', 0, 0, 0, 0, 'empty'),
    ('rgb8', 4, 5, 15, 30, 'truncated'),
    ('rgb8', 4, 5, 10, 60, 'step 10 is less than a row'),
])
def test_bad_colour_images_are_named(encoding, height, width, step, size, message):
    with pytest.raises(ImageFormatError, match=message):
        decode_color(encoding, height, width, step, bytes(size))


def test_depth_in_millimetres_and_metres_with_invalid_readings():
    millimetres = np.array([[0, 1500], [65535, 2000]], np.uint16)
    assert np.allclose(decode_depth('16UC1', 2, 2, 4, millimetres.tobytes()),
                       [[0, 1.5], [65.535, 2.0]])
    metres = np.array([[np.nan, 1.5], [-1.0, np.inf]], np.float32)
    assert np.array_equal(decode_depth('32FC1', 2, 2, 8, metres.tobytes()), [[0, 1.5], [0, 0]])
    with pytest.raises(ImageFormatError, match="depth image encoding 'rgb8'"):
        decode_depth('rgb8', 2, 2, 6, bytes(12))


def test_compressed_images_round_trip_and_corrupt_bytes_are_named():
    ok, jpeg = cv2.imencode('.png', RGB)
    assert np.array_equal(decode_compressed_color('png', jpeg.tobytes()), RGB)
    with pytest.raises(ImageFormatError, match='does not decode'):
        decode_compressed_color('jpeg', b'\xff\xd8 not a jpeg')
    depth = np.array([[0, 1200], [3000, 400]], np.uint16)
    ok, png = cv2.imencode('.png', depth)
    data = COMPRESSED_DEPTH_HEADER.pack(0, 0.0, 0.0) + png.tobytes()
    assert np.allclose(decode_compressed_depth('16UC1; compressedDepth png', data),
                       depth / 1000.0)
    with pytest.raises(ImageFormatError, match='does not decode'):
        decode_compressed_depth('16UC1; compressedDepth png', data[:12] + b'garbage' * 5)
    with pytest.raises(ImageFormatError, match='not supported'):
        decode_compressed_depth('32FC1; compressedDepth rvl', data)


def test_pepper_reads_its_depth_camera_info_and_refuses_compressed_input():
    pepper = camera_topics('pepper', False)
    assert pepper.depth_info == '/naoqi_driver/camera/depth/camera_info'
    assert camera_topics('realsense', False).depth_info is None    # aligned: colour's pixels
    with pytest.raises(StartupError, match="'useCompressed' is true with camera pepper"):
        camera_topics('pepper', True)


def test_roi_depth_averages_valid_readings_and_scales_to_the_depth_image():
    depth = np.zeros((480, 640), np.float32)
    depth[200:280, 280:360] = 2.0
    depth[238, 318] = np.nan
    assert roi_depth(depth, (220, 40, 420, 440), (640, 480)) == pytest.approx(2.0)
    half = cv2.resize(depth, (320, 240), interpolation=cv2.INTER_NEAREST)
    assert roi_depth(half, (220, 40, 420, 440), (640, 480)) == pytest.approx(2.0)
    assert roi_depth(depth, (0, 0, 40, 40), (640, 480)) == 0.0     # no valid reading
    assert roi_depth(depth, (630, 470, 640, 480), (640, 480)) == 0.0   # at the border


def test_back_projection_and_unknown_depth():
    intrinsics = Intrinsics.from_k([615.0, 0, 319.5, 0, 615.0, 239.5, 0, 0, 1])
    # the centre of pixel (319, 239) lies on the optical axis
    assert intrinsics.back_project(320.0, 240.0, 2.0) == pytest.approx((0.0, 0.0, 2.0))
    x, y, z = intrinsics.back_project(320.0 + 61.5, 240.0, 2.0)
    assert (x, z) == pytest.approx((0.2, 2.0))
    assert all(math.isnan(v) for v in intrinsics.back_project(100.0, 100.0, 0.0))
    assert Intrinsics.from_k([0.0] * 9) is None


def test_pairer_matches_by_stamp_within_the_slop():
    pairer = RgbdPairer(slop_s=0.1)
    assert pairer.add_depth(1_000_000_000, 'd1') is None
    assert pairer.add_color(1_030_000_000, 'c1') is None            # a nearer depth may come
    assert pairer.add_depth(1_100_000_000, 'd2') == ('c1', 'd1')    # it did not
    assert pairer.add_color(1_100_000_000, 'c-same') == ('c-same', 'd2')
    assert pairer.add_color(2_000_000_000, 'c2') is None            # no depth yet
    assert pairer.add_depth(2_500_000_000, 'd-late') is None        # beyond the slop
    assert pairer.add_color(2_520_000_000, 'c3') is None
    assert pairer.add_depth(2_600_000_000, 'd-next') == ('c3', 'd-late')
    assert pairer.unpaired_colors == 1                               # c2 never paired


def test_depth_is_absent_without_a_publisher_or_after_long_silence():
    watch = DepthWatch(now=0.0, silence_s=1.0, colors=10)
    watch.color_arrived()
    assert watch.absent(0.1, lambda: 0)         # a bag or camera with colour only
    assert not watch.absent(0.1, lambda: 1)     # its depth may still come
    for _ in range(9):
        watch.color_arrived()
    assert not watch.absent(0.9, lambda: 1)     # 10 frames but not yet 1 s
    assert watch.absent(1.0, lambda: 1) and watch.silent_for(1.0) == 1.0
    watch.depth_arrived(1.2)
    assert not watch.absent(1.2, lambda: 0)     # depth is back


def test_a_slow_depth_stream_or_a_slow_lock_step_node_is_not_absence():
    slow_depth = DepthWatch(now=0.0)
    for frame in range(60):                              # 15 fps colour, 3 fps depth
        if frame % 5 == 0:
            slow_depth.depth_arrived(frame / 15)
        slow_depth.color_arrived()
        assert not slow_depth.absent(frame / 15, lambda: 1)
    lock_step = DepthWatch(now=0.0)
    for frame in range(5):                               # one pair every 3 s
        lock_step.color_arrived()
        assert not lock_step.absent(3.0 * frame, lambda: 1)
        lock_step.depth_arrived(3.0 * frame)


def test_message_bytes_are_an_unsigned_byte_array_of_the_same_bytes():
    pixels = np.arange(24, dtype=np.uint8).reshape(2, 4, 3)
    data = message_bytes(pixels)
    assert data.typecode == 'B' and data.tobytes() == pixels.tobytes()
    assert message_bytes(pixels[:, ::2]).tobytes() == pixels[:, ::2].tobytes()  # strided
    assert message_bytes(np.array([1, 256], np.uint16)).tobytes() == b'\x01\x00\x00\x01'


def test_latest_worker_drops_what_it_cannot_keep_up_with():
    started, release, seen = threading.Event(), threading.Event(), []

    def slow(item):
        seen.append(item)
        started.set()
        release.wait(5)
    worker = LatestWorker(slow, on_error=pytest.fail)
    worker.submit(1)
    assert started.wait(5)
    for item in (2, 3, 4):          # while 1 is processed, only the newest waits
        worker.submit(item)
    release.set()
    wait_for(lambda: worker.processed == 2, 5, what='the newest item')
    worker.stop()
    assert seen[0] == 1 and seen[-1] == 4 and 2 not in seen and 3 not in seen
    assert worker.dropped == 2


def test_latest_worker_with_room_for_two_keeps_the_two_newest_in_order():
    started, release, seen = threading.Event(), threading.Event(), []

    def slow(item):
        seen.append(item)
        started.set()
        release.wait(5)
    worker = LatestWorker(slow, on_error=pytest.fail, capacity=2)
    worker.submit(1)
    assert started.wait(5)
    for item in (2, 3, 4):          # while 1 is processed, 3 and 4 wait; 2 is dropped
        worker.submit(item)
    release.set()
    wait_for(lambda: worker.processed == 3, 5, what='the two newest items')
    worker.stop()
    assert seen == [1, 3, 4] and worker.dropped == 1
    with pytest.raises(ValueError, match='capacity'):
        LatestWorker(slow, on_error=pytest.fail, capacity=0)


def test_latest_worker_reports_a_failing_item_and_goes_on():
    seen, errors = [], []

    def process(item):
        if item == 'odd':
            raise ValueError('an odd frame')
        seen.append(item)
    worker = LatestWorker(process, on_error=errors.append)
    for item in ('first', 'odd', 'next'):
        worker.submit(item)
        wait_for(lambda: worker.processed + worker.failed + worker.dropped == worker.submitted,
                 5, what=f'{item} processed')
    worker.stop()
    assert seen == ['first', 'next'] and worker.failed == 1
    assert [str(error) for error in errors] == ['an odd frame']


def test_a_frame_that_fails_in_processing_is_counted_and_the_next_ones_go_on(ros):
    """An unexpected exception in a node's frame processing (injected here) neither ends
    the worker nor goes unnoticed: it is counted (a /diagnostics value) and later frames
    are processed."""
    topics = camera_topics('realsense', False)
    processed = []

    def on_frame(frame):
        if not processed:
            processed.append('failed')
            raise RuntimeError('injected failure')
        processed.append(frame.header.stamp)
    camera = RgbdInput(ros.node, topics, on_frame, image_timeout_s=5.0)
    feed = CameraFeed(ros.node)
    try:
        wait_for(lambda: len(processed) >= 3, 30, what='frames after the failure')
    finally:
        feed.close()
        camera.close()
    assert camera.counts['failed'] == 1 and processed[0] == 'failed'

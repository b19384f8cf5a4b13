"""The bag player against a slow node in another process: lock-step answers every frame."""

import sys
from pathlib import Path

import pytest

from bag_factory import write_image_bag
from conftest import wait_for
from dec_bags.player import BagPlayer, EchoTracker
from dec_bags.ros_io import header_stamp_ns, message_class

PEER = Path(__file__).parents[1] / 'peers' / 'slow_echo_peer.py'
FRAMES = 20


@pytest.fixture
def echo_setup(ros, process_runner, tmp_path):
    stamps = write_image_bag(tmp_path / 'images', frames=FRAMES)
    tracker = EchoTracker()
    answered = []

    def on_echo(cdr):
        answered.append(header_stamp_ns(cdr))
        tracker.notify('/echo', cdr)
    ros.node.create_subscription(message_class('dec_interfaces/msg/PersonDetection'), '/echo',
                                 on_echo, 100, raw=True)
    peer = process_runner([sys.executable, PEER], name='slow_echo')
    return tmp_path / 'images', stamps, tracker, answered, peer


@pytest.fixture
def player(ros, echo_setup):
    bag, _stamps, tracker, _answered, _peer = echo_setup
    player = BagPlayer(ros.node, bag, rate=0.0, tracker=tracker,
                       lockstep={'/camera/color/image_raw': ['/echo']})
    assert player.wait_for_subscribers(30) == []
    wait_for(lambda: ros.node.count_publishers('/echo') > 0, 30, what='the echo peer')
    yield player
    player.close()


def test_lockstep_answers_every_frame_in_order_where_free_play_drops(echo_setup, player):
    _bag, stamps, _tracker, answered, _peer = echo_setup
    stats = player.play()
    assert stats.published['/camera/color/image_raw'] == FRAMES
    assert stats.lockstep_misses == []
    wait_for(lambda: len(set(answered)) >= FRAMES, 5, what='all answers')
    # in order; the first frame may have been answered twice (sent again until answered)
    assert list(dict.fromkeys(answered)) == stamps

    # The contrast that makes lock-step necessary for deterministic regression runs: the
    # same bag as fast as possible, without waiting, loses frames at the slow node. (The
    # same publisher: the peer has matched it, so nothing is lost to discovery.)
    answered.clear()
    stats = player.play(lockstep=False)
    assert stats.published['/camera/color/image_raw'] == FRAMES
    wait_for(lambda: answered, 5, what='any answer')
    settled = []
    wait_for(lambda: settled.append(len(answered)) or settled[-1:] == settled[-2:-1], 5,
             interval=0.5, what='the answers to stop')
    assert 0 < len(answered) < FRAMES


def test_header_stamp_is_read_from_cdr():
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Image
    image = Image()
    image.header.stamp.sec, image.header.stamp.nanosec = 1_700_000_001, 250
    assert header_stamp_ns(serialize_message(image)) == 1_700_000_001 * 10**9 + 250
    assert header_stamp_ns(b'\x00\x01') is None

"""Silent inputs named with what the graph carries instead: the drivers started as their
READMEs say (naoqi_driver2's /audio, rs_launch.py's /camera/camera/..., no alignment)."""

from dec_common.core.silent_inputs import SilenceWatch, WatchedInput, silence_warning

AUDIO_TYPE = 'naoqi_bridge_msgs/msg/AudioBuffer'
IMAGE_TYPE = 'sensor_msgs/msg/Image'
AUDIO = WatchedInput('audio', '/naoqi_driver/audio', AUDIO_TYPE, 'microphone_topic')
ALIGNED = WatchedInput('depth image', '/camera/aligned_depth_to_color/image_raw', IMAGE_TYPE)
COLOUR = WatchedInput('colour image', '/camera/color/image_raw', IMAGE_TYPE)

# naoqi_driver.launch.py: the node /naoqi_driver in /, its topics relative
NAOQI_BY_ITS_README = [('/audio', [AUDIO_TYPE]), ('/camera/front/image_raw', [IMAGE_TYPE]),
                       ('/rosout', ['rcl_interfaces/msg/Log'])]
# rs_launch.py defaults: camera_namespace and camera_name both 'camera', no alignment
REALSENSE_BY_ITS_README = [('/camera/camera/color/image_raw', [IMAGE_TYPE]),
                           ('/camera/camera/depth/image_rect_raw', [IMAGE_TYPE])]


def test_audio_where_naoqi_drivers_readme_puts_it_names_the_launch_argument():
    assert silence_warning(AUDIO, 5.2, NAOQI_BY_ITS_README) == (
        'no audio on /naoqi_driver/audio for 5 s; /audio carries '
        'naoqi_bridge_msgs/msg/AudioBuffer: /audio is where its driver publishes it when '
        'started as its README says: launch with driver_layout:=readme, or set '
        'microphone_topic')


def test_audio_on_another_topic_is_named_with_the_parameter_to_set():
    assert silence_warning(AUDIO, 5.2, [('/mic', [AUDIO_TYPE])]) == (
        'no audio on /naoqi_driver/audio for 5 s; /mic carries '
        'naoqi_bridge_msgs/msg/AudioBuffer: set microphone_topic or remap')


def test_colour_where_rs_launch_puts_it_names_the_launch_argument_and_the_remapping():
    warning = silence_warning(COLOUR, 6.0, REALSENSE_BY_ITS_README)
    assert warning == (
        'no colour image on /camera/color/image_raw for 6 s; /camera/camera/color/image_raw, '
        '/camera/camera/depth/image_rect_raw carry sensor_msgs/msg/Image: '
        '/camera/camera/color/image_raw is where its driver publishes it when started as its '
        'README says: launch with driver_layout:=readme, or remap (--ros-args -r '
        '/camera/color/image_raw:=/camera/camera/color/image_raw)')


def test_a_topic_without_a_parameter_gets_the_remapping_to_type():
    warning = silence_warning(COLOUR, 6.0, [('/webcam/image', [IMAGE_TYPE])])
    assert warning.endswith('/webcam/image carries sensor_msgs/msg/Image: remap (--ros-args '
                            '-r /camera/color/image_raw:=/webcam/image)')


def test_depth_that_exists_but_is_not_aligned_says_how_to_align_it():
    warning = silence_warning(ALIGNED, 5.0, REALSENSE_BY_ITS_README)
    assert warning.endswith('aligned depth is off (/camera/camera/depth/image_rect_raw is '
                            'published): start the RealSense with align_depth.enable:=true')


def test_aligned_depth_elsewhere_is_named_rather_than_alignment():
    graph = REALSENSE_BY_ITS_README + [('/camera/camera/aligned_depth_to_color/image_raw',
                                        [IMAGE_TYPE])]
    assert 'align_depth.enable' not in silence_warning(ALIGNED, 5.0, graph)
    assert '/camera/camera/aligned_depth_to_color/image_raw' in silence_warning(ALIGNED, 5.0,
                                                                               graph)


def test_compressed_input_beside_a_raw_only_driver_names_the_plugins_or_raw_input():
    """useCompressed with a RealSense whose image_transport plugins are missing: the raw
    topics are there (aligned depth too), their compressed twins are not."""
    compressed = 'sensor_msgs/msg/CompressedImage'
    graph = [('/camera/color/image_raw', [IMAGE_TYPE]),
             ('/camera/aligned_depth_to_color/image_raw', [IMAGE_TYPE])]
    for watched in (WatchedInput('colour image', '/camera/color/image_raw/compressed',
                                 compressed),
                    WatchedInput('depth image',
                                 '/camera/aligned_depth_to_color/image_raw/compressedDepth',
                                 compressed)):
        raw = watched.topic.rsplit('/', 1)[0]
        assert silence_warning(watched, 5.0, graph, (watched.topic,)) == (
            f'no {watched.what} on {watched.topic} for 5 s; {raw} is published raw, not '
            "compressed: install the driver's image_transport plugins "
            '(image_transport_plugins) or set useCompressed: false')


def test_the_nodes_other_inputs_are_never_offered():
    """A lock-step replay pausing the colour (its depth just sent) must not suggest the
    depth topic for colour."""
    graph = [(ALIGNED.topic, [IMAGE_TYPE]), (COLOUR.topic, [IMAGE_TYPE])]
    watch = SilenceWatch([COLOUR, ALIGNED], now=0.0, timeout_s=5.0)
    watch.arrived(ALIGNED.topic, 5.5)
    assert watch.due(6.0, lambda: graph) == [
        'no colour image on /camera/color/image_raw for 6 s; no other topic of type '
        'sensor_msgs/msg/Image is published: is the driver running?']


def test_nothing_of_the_type_asks_whether_the_driver_runs():
    assert silence_warning(AUDIO, 5.0, REALSENSE_BY_ITS_README).endswith(
        'no other topic of type naoqi_bridge_msgs/msg/AudioBuffer is published: '
        'is the driver running?')


def test_a_silence_is_warned_after_the_timeout_repeated_and_its_end_said_once():
    watch = SilenceWatch([AUDIO], now=0.0, timeout_s=5.0, repeat_s=10.0)
    asked = []

    def graph():
        asked.append(1)
        return NAOQI_BY_ITS_README
    assert watch.due(4.9, graph) == [] and not asked      # the graph is not asked before
    assert len(watch.due(5.0, graph)) == 1
    assert watch.due(14.0, graph) == []                    # throttled
    assert watch.due(15.0, graph)[0].startswith('no audio on /naoqi_driver/audio for 15 s')
    assert watch.arrived('/naoqi_driver/audio', 16.0) == 'audio on /naoqi_driver/audio: arriving'
    assert watch.arrived('/naoqi_driver/audio', 16.1) is None
    assert watch.due(20.0, graph) == []
    # it stops again: warned anew after the timeout, and its return said again
    assert len(watch.due(21.1, graph)) == 1
    assert watch.arrived('/naoqi_driver/audio', 22.0) == (
        'audio on /naoqi_driver/audio: arriving again')


def test_an_input_that_arrives_in_time_is_never_mentioned():
    watch = SilenceWatch([AUDIO, COLOUR], now=0.0, timeout_s=5.0)
    for step in range(100):
        now = step * 0.1
        assert watch.arrived(AUDIO.topic, now) is None
        assert watch.arrived(COLOUR.topic, now) is None
        assert watch.due(now, lambda: []) == []

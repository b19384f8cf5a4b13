"""cleanup drops what configure built: speech_recognition's array recorder (about 42 s of the
four microphones), its noise learner and the models, seen through weak references in one
process (no other node, no topics needed)."""

import gc
import weakref

import pytest


@pytest.fixture
def context():
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    context.shutdown()


def test_cleanup_releases_the_recorder_the_noise_learner_and_the_models(context):
    from rclpy.parameter import Parameter
    from dec_common.managed_node import INACTIVE, UNCONFIGURED
    from speech_event.speech_event_implementation import SpeechRecognitionNode
    node = SpeechRecognitionNode(context=context,
                                 parameter_overrides=[Parameter('autostart', value=False)])
    try:
        node.trigger_configure()
        assert node.lifecycle_state == INACTIVE, node.configure_failure
        # (the packaged configuration: the array beamformed, MVDR learning the noise)
        built = {name: weakref.ref(getattr(node, name)) for name in (
            '_recorder', '_noise_learner', '_transcriber', '_front_end', '_beamformer')}
        node.trigger_cleanup()
        assert node.lifecycle_state == UNCONFIGURED
        gc.collect()
        assert [name for name, ref in built.items() if ref() is not None] == []
    finally:
        node.destroy_node()

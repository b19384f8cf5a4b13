"""Who is speaking, through the real nodes: the two_speakers scene (two people standing at
known places, each speaking in turn from where they stand, and someone out of view once)
replayed once, lock-step, through person_detection, speech_recognition (continuous),
speech_localization, speaker_matching and ros4hri_bridge. Each transcript is timed in the
audio's clock, tied to the person track standing where the truth says the speaker stood (to
nobody for the one out of view), and carried by that person's voice in ROS4HRI (the
unmatched voice for nobody's)."""

import json
import math

import pytest

from appearing_topics import AppearingTopicsRecorder
from conftest import RosHarness, needs_fan_recording
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.processes import default_params_file
from dec_bags.speaker_truth import actor_of_track, seconds, truth_segment
from dec_common.core.stamps import stamp_ns
from hri_bridge import topics as hri_topics
from hri_bridge.core.rep155_ids import UNMATCHED_VOICE_ID, voice_id
from launch_all.core.nodes import NODES
from person_detection import topics as person_topics
from speech_event import topics as speech_topics
from speech_event.speech_event_parameters import SPEAKER_MATCHING_PARAMETERS
from test_replay import read_bag, replay

pytestmark = needs_fan_recording

NODES_RUN = ('person_detection', 'speech_recognition', 'speech_localization',
             'speaker_matching', 'ros4hri_bridge')
TOLERANCE_DEG = next(s.default for s in SPEAKER_MATCHING_PARAMETERS if s.name == 'tolerance_deg')
# the localization's error in a reverberant room is a few degrees (speech_event README)
SOUND_AZIMUTH_ERROR_DEG = 8.0
# the utterance's audio starts with the pre-speech buffer and the onset lookback (1.2 s at
# most before the speech); it ends where the VAD hears the silence begin
LEAD_IN_S = 1.5
END_ERROR_S = 0.5


def voice_recorder(node):
    """The bridge's voice topics and persons' voice_id topics, subscribed as they appear."""
    from hri_msgs.msg import LiveSpeech
    from std_msgs.msg import String
    return AppearingTopicsRecorder(
        node, lambda topic: topic.startswith('/humans/voices/') or topic.endswith('/voice_id'),
        {'hri_msgs/msg/LiveSpeech': LiveSpeech, 'std_msgs/msg/String': String})


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp('two_speakers')
    bag = write_bag(SCENARIOS['two_speakers'](), out)
    truth = json.loads((out / 'two_speakers.truth.json').read_text())
    continuous = out / 'continuous.yaml'
    continuous.write_text('speech_recognition:\n  ros__parameters:\n    action_server: false\n')
    params = []
    for path in dict.fromkeys(default_params_file(NODES[name]) for name in NODES_RUN):
        params += ['--params-file', path]
    harness = RosHarness('speaker_test')
    watcher = voice_recorder(harness.node)
    try:
        result = replay('--bag', bag, '--out', out / 'run', '--nodes', ','.join(NODES_RUN),
                        '--lockstep', *params, '--params-file', continuous,
                        # the last transcript may come seconds after the audio when loaded
                        '--settle', '6', timeout=480)
    finally:
        voices = watcher.close()
        harness.close()
    assert result.returncode == 0, result.stdout + result.stderr
    return read_bag(out / 'run'), truth, voices


def test_each_utterance_is_timed_in_the_audio_clock_beside_the_unchanged_text(run):
    recorded, truth, _ = run
    utterances = recorded[speech_topics.UTTERANCE]
    # one utterance per turn; the spec's /speech_event/text carries the same transcripts
    assert len(utterances) == len(truth['audio']['segments'])
    assert [m.data for m in recorded[speech_topics.TEXT]] == [u.text for u in utterances]
    for utterance in utterances:
        segment = truth_segment(utterance.start, utterance.end, truth)
        start, end = seconds(utterance.start, truth), seconds(utterance.end, truth)
        assert segment['start_s'] - LEAD_IN_S <= start <= segment['start_s'], (segment, start)
        assert abs(end - segment['end_s']) <= END_ERROR_S, (segment, end)
        assert utterance.header.stamp == utterance.start


def test_each_utterance_is_tied_to_the_person_standing_where_its_speaker_stood(run):
    recorded, truth, _ = run
    attributed = recorded[speech_topics.SPEAKER]
    assert [a.text for a in attributed] == [u.text for u in recorded[speech_topics.UTTERANCE]]
    speakers, nobody = set(), 0
    for answer in attributed:
        segment = truth_segment(answer.start, answer.end, truth)
        assert abs(answer.azimuth - segment['azimuth_deg']) <= SOUND_AZIMUTH_ERROR_DEG
        assert answer.localization_estimates >= 1 and answer.candidates == 2
        assert answer.header.frame_id == 'Head'
        if not segment['speaker']:       # out of view: far from both people
            assert answer.person_label_id == '', (answer, segment)
            assert math.isnan(answer.person_azimuth) and math.isnan(answer.angular_difference)
            nobody += 1
            continue
        assert answer.person_label_id, (answer, segment)
        assert actor_of_track(answer.person_label_id, recorded[person_topics.DATA],
                              truth) == segment['speaker']
        assert answer.angular_difference <= TOLERANCE_DEG
        speakers.add(answer.person_label_id)
    assert len(speakers) == 2 and nobody == 1   # both people under their own tracks


def test_the_bridge_gives_each_person_a_voice_that_carries_their_speech(run):
    recorded, _, voices = run
    attributed = recorded[speech_topics.SPEAKER]
    tracked = {voice for ids in recorded[hri_topics.VOICES_TRACKED] for voice in ids.ids}
    for label in {a.person_label_id for a in attributed}:
        voice = voice_id(label)
        assert voice in tracked
        speech = voices.get(hri_topics.voice_speech(voice), [])
        said = [a for a in attributed if a.person_label_id == label]
        assert [(s.final, stamp_ns(s.header.stamp)) for s in speech] == \
            [(a.text, stamp_ns(a.start)) for a in said]
        assert all(s.locale == 'en_US' and s.incremental == '' for s in speech)
        if label:
            assert [m.data for m in voices[hri_topics.person_voice_id('p' + label)]] == [voice]
    assert UNMATCHED_VOICE_ID in tracked      # the one out of view had a voice, no person
    assert not any(m.data == UNMATCHED_VOICE_ID for topic, messages in voices.items()
                   if topic.endswith('/voice_id') for m in messages)


def test_the_stamped_estimates_are_the_localization_outputs_with_their_confidence(run):
    recorded, _, _ = run
    estimates = recorded[speech_topics.ESTIMATE]
    assert estimates
    assert [e.azimuth for e in estimates] == [a.data for a in recorded[speech_topics.AZIMUTH]]
    assert [e.confidence for e in estimates] == \
        [c.data for c in recorded[speech_topics.CONFIDENCE]]
    assert [e.header for e in estimates] == \
        [d.header for d in recorded[speech_topics.DIRECTION]]


# --- the person message as speaker_matching reads it (no nodes: the function its callback
# calls, on real PersonDetection messages) -------------------------------------------------

def _tracks_message(*tracks):
    """tracks: (id, class name, optical-frame position); one frame at 2 s."""
    from builtin_interfaces.msg import Time
    from dec_interfaces.msg import PersonDetection
    from geometry_msgs.msg import Point
    message = PersonDetection()
    message.header.stamp = Time(sec=2)
    message.person_label_id = [t[0] for t in tracks]
    message.class_names = [t[1] for t in tracks]
    message.class_ids = [0 if t[1] == 'person' else 56 for t in tracks]
    message.confidences = [0.9 for _ in tracks]
    message.centroids = [Point(x=320.0, y=240.0, z=t[2][2]) for t in tracks]
    message.width = [80.0 for _ in tracks]
    message.height = [200.0 for _ in tracks]
    message.positions = [Point(x=t[2][0], y=t[2][1], z=t[2][2]) for t in tracks]
    return message


def test_a_chair_where_the_voice_comes_from_never_gets_the_voice():
    """person_detection with targetClasses wider than person (a chair, COCO 56) sends the
    chair's track in the same message: the speaker is the person, or nobody, never the
    chair."""
    from speech_event.core.speaker_matching import (CameraMount, MatchSettings,
                                                    SoundEstimate, SpeakerMatcher,
                                                    tracked_people)
    mount = CameraMount((0.0868, 0.0, 0.0631))
    settings = MatchSettings(tolerance_deg=15.0, localization_margin_s=0.25,
                             person_margin_s=1.0)
    # the chair straight ahead, where the sound is; the person 1.5 m to the right at 2 m
    scene = _tracks_message(('3', 'chair', (0.0, 0.3, 2.0)), ('7', 'person', (1.5, 0.0, 2.0)))
    for sound_deg, speaker in ((0.0, ''), (-36.0, '7')):
        matcher = SpeakerMatcher(settings, history_s=30.0)
        matcher.add_sightings(*tracked_people(scene, mount, None))
        for k in range(3):
            matcher.add_estimate(SoundEstimate(round((1.5 + 0.5 * k) * 1e9), sound_deg, 1.0))
        match = matcher.match(round(1.5e9), round(2.5e9))
        assert match.person_label_id == speaker, (sound_deg, match)
        assert match.candidates == 1


def test_a_person_message_whose_arrays_disagree_is_refused_naming_them():
    from speech_event.core.speaker_matching import CameraMount, tracked_people
    scene = _tracks_message(('7', 'person', (1.5, 0.0, 2.0)))
    scene.positions = []
    with pytest.raises(ValueError, match='positions 0'):
        tracked_people(scene, CameraMount((0.0, 0.0, 0.0)), None)

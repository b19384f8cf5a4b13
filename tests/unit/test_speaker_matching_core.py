"""Speaker matching's core without ROS: the camera mount, person azimuths (from depth, from
the image bearing), the circular mean, the matching rule and its history; and the timeline
that times the recognizer's utterances."""

import math

import numpy as np
import pytest

from dec_common.core.depth_sampling import Intrinsics
from speech_event.core.speaker_matching import (CameraMount, MatchSettings, PersonSighting,
                                                SoundEstimate, SpeakerMatcher,
                                                circular_mean_deg, match_speaker,
                                                person_sightings, wrap_deg)
from speech_event.core.stream_timeline import StreamTimeline

NAN = float('nan')
S = 1_000_000_000
LEVEL = CameraMount((0.0868, 0.0, 0.0631))
SETTINGS = MatchSettings(tolerance_deg=15.0, localization_margin_s=0.25, person_margin_s=1.0)
INTRINSICS = Intrinsics(615.0, 615.0, 319.5, 239.5)


def _estimates(azimuths, start_s=1.0, step_s=0.5, confidence=1.0):
    return [SoundEstimate(round((start_s + k * step_s) * S), a, confidence)
            for k, a in enumerate(azimuths)]


def _sightings(*people, times_s=(1.0, 1.5, 2.0)):
    return [PersonSighting(label, round(t * S), azimuth)
            for t in times_s for label, azimuth in people]


# --- the camera mount ------------------------------------------------------------------------

def test_a_level_camera_sees_ahead_along_the_head_x_and_right_along_minus_y():
    head = LEVEL.to_head([[0.0, 0.0, 2.0], [1.0, 0.0, 2.0], [0.0, 1.0, 2.0]])
    assert head[0] == pytest.approx([2.0868, 0.0, 0.0631])
    assert head[1] == pytest.approx([2.0868, -1.0, 0.0631])     # image right: robot's right
    assert head[2] == pytest.approx([2.0868, 0.0, -0.9369])     # image down: down


def test_a_camera_pitched_down_sees_points_below_its_axis_at_the_head_height():
    tilted = CameraMount((0.0, 0.0, 0.0), (0.0, 30.0, 0.0))
    # a point 2 m along the tilted optical axis is below the head, ahead of it
    head = tilted.to_head([[0.0, 0.0, 2.0]])[0]
    assert head == pytest.approx([2.0 * math.cos(math.radians(30)), 0.0,
                                  -2.0 * math.sin(math.radians(30))])
    assert np.linalg.det(tilted.rotation()) == pytest.approx(1.0)


def test_a_yawed_camera_turns_the_azimuths_by_its_yaw():
    left = CameraMount((0.0, 0.0, 0.0), (0.0, 0.0, 40.0))
    [sighting] = person_sightings(['1'], [[0.0, 0.0, 3.0]], [[319.5, 239.5]], 0, left, None)
    assert sighting.azimuth_deg == pytest.approx(40.0)


# --- person azimuths --------------------------------------------------------------------------

def test_person_azimuths_come_from_their_positions_in_the_head_frame():
    sightings = person_sightings(['3', '4'], [[-0.6, 0.1, 2.0], [0.5, 0.0, 1.5]],
                                 [[135.0, 270.0], [525.0, 240.0]], 7, LEVEL, INTRINSICS)
    assert [s.label for s in sightings] == ['3', '4']
    assert sightings[0].azimuth_deg == pytest.approx(math.degrees(math.atan2(0.6, 2.0868)))
    assert sightings[1].azimuth_deg == pytest.approx(math.degrees(math.atan2(-0.5, 1.5868)))
    assert all(s.stamp_ns == 7 for s in sightings)


def test_a_track_without_depth_takes_its_image_bearing_or_is_skipped():
    # box coordinates: pixel i spans [i, i + 1), so the principal point 319.5 is at u 320
    u = 320.0 - 615.0 * math.tan(math.radians(20.0))   # 20 degrees to the left
    with_bearing = person_sightings(['5'], [[NAN, NAN, NAN]], [[u, 100.0]], 0, LEVEL,
                                    INTRINSICS)
    assert len(with_bearing) == 1
    assert with_bearing[0].azimuth_deg == pytest.approx(20.0)
    assert person_sightings(['5'], [[NAN, NAN, NAN]], [[u, 100.0]], 0, LEVEL, None) == []


# --- circular means ---------------------------------------------------------------------------

def test_the_circular_mean_is_weighted_and_wraps_around_180():
    assert circular_mean_deg([170.0, -170.0]) == pytest.approx(180.0)
    assert circular_mean_deg([10.0, 40.0], [2.0, 1.0]) == pytest.approx(
        math.degrees(math.atan2(2 * math.sin(math.radians(10)) + math.sin(math.radians(40)),
                                2 * math.cos(math.radians(10)) + math.cos(math.radians(40)))))
    assert math.isnan(circular_mean_deg([]))
    assert math.isnan(circular_mean_deg([0.0, 180.0]))
    assert wrap_deg(-180.0) == 180.0 and wrap_deg(350.0) == -10.0


# --- the matching rule ------------------------------------------------------------------------

def test_the_person_nearest_the_sound_within_the_tolerance_is_the_speaker():
    match = match_speaker(1 * S, 2 * S, _estimates([18.0, 22.0, 20.0]),
                          _sightings(('1', 19.0), ('2', -20.0)), SETTINGS)
    assert match.person_label_id == '1'
    assert match.azimuth_deg == pytest.approx(20.0, abs=0.1) and match.estimates == 3
    assert match.person_azimuth_deg == pytest.approx(19.0)
    assert match.difference_deg == pytest.approx(1.0, abs=0.1)
    assert match.candidates == 2


def test_nobody_within_the_tolerance_matches_nobody():
    match = match_speaker(1 * S, 2 * S, _estimates([60.0, 62.0]),
                          _sightings(('1', 19.0), ('2', -20.0)), SETTINGS)
    assert match.person_label_id == ''
    assert match.azimuth_deg == pytest.approx(61.0, abs=0.1)
    assert math.isnan(match.person_azimuth_deg) and math.isnan(match.difference_deg)
    assert match.candidates == 2


def test_of_two_people_close_in_azimuth_the_nearer_to_the_sound_is_chosen():
    match = match_speaker(1 * S, 2 * S, _estimates([16.0, 17.0, 15.0]),
                          _sightings(('1', 10.0), ('2', 18.0)), SETTINGS)
    assert match.person_label_id == '2'
    assert match.difference_deg == pytest.approx(2.0, abs=0.1)


def test_confident_estimates_weigh_more():
    estimates = _estimates([-18.0], confidence=0.2) + _estimates([20.0, 21.0], start_s=1.5,
                                                                 confidence=2.0)
    match = match_speaker(1 * S, 2 * S, estimates, _sightings(('1', 19.0), ('2', -20.0)),
                          SETTINGS)
    assert match.person_label_id == '1'


def test_no_localization_in_the_span_matches_nobody():
    # the estimates are of another utterance, seconds later
    match = match_speaker(1 * S, 2 * S, _estimates([19.0, 19.0], start_s=5.0),
                          _sightings(('1', 19.0)), SETTINGS)
    assert (match.person_label_id, match.estimates) == ('', 0)
    assert math.isnan(match.azimuth_deg)


def test_no_person_seen_in_the_span_matches_nobody():
    match = match_speaker(1 * S, 2 * S, _estimates([19.0]),
                          _sightings(('1', 19.0), times_s=(8.0,)), SETTINGS)
    assert (match.person_label_id, match.candidates) == ('', 0)


def test_a_person_with_missing_depth_is_matched_by_the_image_bearing():
    u = 319.5 - 615.0 * math.tan(math.radians(20.0))
    sightings = person_sightings(['1', '2'], [[NAN, NAN, NAN], [0.8, 0.0, 2.0]],
                                 [[u, 240.0], [565.0, 240.0]], 1 * S, LEVEL, INTRINSICS)
    match = match_speaker(1 * S, 2 * S, _estimates([21.0]), sightings, SETTINGS)
    assert match.person_label_id == '1'


def test_the_matcher_forgets_what_is_older_than_its_history():
    matcher = SpeakerMatcher(SETTINGS, history_s=5.0)
    for estimate in _estimates([19.0, 19.0]):
        matcher.add_estimate(estimate)
    matcher.add_sightings(1 * S, _sightings(('1', 19.0), times_s=(1.0,)))
    assert matcher.match(1 * S, 2 * S).person_label_id == '1'
    matcher.add_estimate(SoundEstimate(10 * S, -40.0, 1.0))
    matcher.add_sightings(10 * S, [])
    assert matcher.match(1 * S, 2 * S).person_label_id == ''


# --- the utterance timeline -------------------------------------------------------------------

def test_positions_of_the_resampled_stream_are_timed_by_their_input_buffer():
    timeline = StreamTimeline(48000, 16000, keep_s=60.0)
    timeline.add_buffer(10 * S, 4096)
    timeline.add_buffer(10 * S + 85_400_000, 4096)      # a little late: its own start
    assert timeline.time_ns(0) == 10 * S
    assert timeline.time_ns(1000) == 10 * S + round(3000 * S / 48000)
    # position 1400 is input sample 4200, 104 samples into the second buffer
    assert timeline.time_ns(1400) == 10 * S + 85_400_000 + round(104 * S / 48000)


def test_the_timeline_keeps_its_history_and_starts_again_on_reset():
    timeline = StreamTimeline(48000, 16000, keep_s=1.0)
    for k in range(30):
        timeline.add_buffer(k * 64_000_000, 3072)     # 64 ms each
    # the first buffers are forgotten: position 0 is timed from the oldest kept at the rate
    assert timeline.time_ns(29 * 1024) == 29 * 64_000_000
    assert timeline.time_ns(0) == 0
    timeline.reset()
    with pytest.raises(ValueError):
        timeline.time_ns(0)
    timeline.add_buffer(5 * S, 4096)
    assert timeline.time_ns(0) == 5 * S


# --- the generated scene and the voices' ids --------------------------------------------------

def test_the_two_speakers_scene_speaks_from_where_its_people_stand():
    from dec_bags.generate import SCENARIOS
    from speech_event.speech_event_parameters import PEPPER_HEAD_CAMERA_TRANSLATION_M
    scenario = SCENARIOS['two_speakers']()
    intrinsics = scenario.video.intrinsics
    mount = CameraMount(tuple(PEPPER_HEAD_CAMERA_TRANSLATION_M))
    where = {}
    for actor in scenario.video.actors:
        column, depth = actor.track[0]
        assert set(actor.track) == {(column, depth)}          # standing still
        [sighting] = person_sightings([actor.id], [intrinsics.back_project(column, 100.0, depth)],
                                      [[column, 100.0]], 0, mount, None)
        where[actor.id] = sighting.azimuth_deg
    assert abs(where['astronaut'] - where['grace_hopper']) > 2 * SETTINGS.tolerance_deg
    assert len(scenario.speakers) == len(scenario.audio.utterances) == 5
    assert set(scenario.speakers) == set(where) | {''}
    for speaker, utterance in zip(scenario.speakers, scenario.audio.utterances):
        if speaker:
            assert utterance.azimuth_deg == pytest.approx(where[speaker], abs=1e-9)
        else:   # out of view, and so is its front-back mirror image
            mirror = wrap_deg(180.0 - utterance.azimuth_deg)
            assert all(abs(wrap_deg(a - d)) > 2 * SETTINGS.tolerance_deg
                       for a in (utterance.azimuth_deg, mirror) for d in where.values())
    assert scenario.duration_s >= scenario.video.n_frames / scenario.video.fps - 0.2


def test_a_voice_per_matched_person_and_one_for_speech_tied_to_nobody():
    from hri_bridge.core import rep155_ids
    assert rep155_ids.voice_id('3') == 'v3'
    assert rep155_ids.voice_id('') == rep155_ids.UNMATCHED_VOICE_ID == 'v_unmatched'
    assert all(rep155_ids.is_valid_topic_token(rep155_ids.voice_id(label))
               for label in ('', '3', '1000002'))

"""Golden-output regression: the short sample replayed lock-step through the whole stack
(in one process) scores within bounds against its ground truth, under each of the CPU's
Whisper kernels (cpu_kernels); scripts/compare fails a run past a bound and agrees with
itself."""

import json
import subprocess

import pytest

from conftest import WORKSPACE, needs_fan_recording
from cpu_kernels import kernel_env, transcript_kernels
from dec_bags.compare import score_against_truth, verdicts, TRUTH_BOUNDS
from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.run_outputs import Box, RunOutputs

CONTINUOUS = WORKSPACE / 'launch_all' / 'config' / 'continuous_speech.yaml'


def script(name, *args, timeout=240, env=None):
    return subprocess.run([str(WORKSPACE / 'scripts' / name), *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture(scope='module', params=transcript_kernels())
def golden_run(tmp_path_factory, request):
    out = tmp_path_factory.mktemp(f'regression_{request.param}')
    bag = write_bag(SCENARIOS['sample_short'](), out)
    configs = [WORKSPACE / package / 'config' / name for package, name in (
        ('person_detection', 'person_detection_configuration.yaml'),
        ('face_detection', 'face_detection_configuration.yaml'),
        ('speech_event', 'speech_event_configuration.yaml'))]
    params = [item for path in configs + [CONTINUOUS] for item in ('--params-file', path)]
    result = script('replay', '--bag', bag, '--out', out / 'run', '--lockstep',
                    '--in-one-process', *params, env=kernel_env(request.param))
    assert result.returncode == 0, result.stdout + result.stderr
    return out / 'run', out / 'sample_short.truth.json'


@needs_fan_recording
def test_the_stack_scores_within_bounds_against_the_truth(golden_run):
    run, truth = golden_run
    result = script('compare', run, '--truth', truth, '--json')
    assert result.returncode == 0, result.stdout + result.stderr
    metrics = json.loads(result.stdout)
    assert set(metrics) == set(TRUTH_BOUNDS)
    assert all(m['pass'] for m in metrics.values())
    strict = script('compare', run, '--truth', truth, '--threshold', 'person_recall=1.01')
    assert strict.returncode == 1 and 'person_recall' in strict.stdout and 'FAIL' in strict.stdout


def test_a_run_agrees_with_itself_as_reference(golden_run):
    run, _ = golden_run
    result = script('compare', run, '--reference', run, '--json')
    assert result.returncode == 0, result.stdout
    assert json.loads(result.stdout)['person_agreement']['value'] == 1.0


def _truth_frame(stamp, box, position):
    return {'stamp_ns': stamp, 'people': [{'id': 'a', 'visible_box': box,
                                           'position': position, 'occluded_fraction': 0.0}]}


def test_scoring_counts_misses_id_switches_and_position_error():
    truth = {'start_ns': 0, 'audio': None, 'video': {
        'actors': [{'id': 'a', 'faces_camera': True}],
        'frames': [_truth_frame(s, [0, 0, 10, 20], [0.0, 0.0, 2.0]) for s in (1, 2, 3, 4)]}}
    seen = {1: '1', 2: '1', 3: '7'}           # frame 4 missed; the id changes at frame 3
    run = RunOutputs({s: [Box(label, 0, 0, 10, 20, (0.0, 0.0, 2.5))] for s, label in
                      seen.items()}, {}, [], [], [], {})
    metrics = score_against_truth(run, truth)
    assert metrics['person_recall'] == 0.75 and metrics['person_precision'] == 1.0
    assert metrics['id_switches'] == 1
    assert metrics['position_error_m'] == pytest.approx(0.5)
    failed = [row[0] for row in verdicts(metrics, TRUTH_BOUNDS) if not row[-1]]
    assert failed == ['person_recall', 'position_error_m']

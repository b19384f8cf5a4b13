"""Entry points of the speech_event nodes: start one, spin it, stop it."""

import sys

from dec_common.node_runner import run_node


def main_speech_recognition(args=None):
    from speech_event.speech_event_implementation import SpeechRecognitionNode
    sys.exit(run_node(SpeechRecognitionNode, args))


def main_speech_localization(args=None):
    from speech_event.speech_event_localization import SpeechLocalizationNode
    sys.exit(run_node(SpeechLocalizationNode, args))


def main_speaker_matching(args=None):
    from speech_event.speech_event_speaker_matching import SpeakerMatchingNode
    sys.exit(run_node(SpeakerMatchingNode, args))


def main_audio_recorder(args=None):
    from speech_event.speech_event_recorder import AudioRecorderNode
    sys.exit(run_node(AudioRecorderNode, args))

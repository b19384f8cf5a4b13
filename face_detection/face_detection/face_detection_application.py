"""Entry point of the face_detection node: start it, spin it, stop it."""

import sys

from dec_common.node_runner import run_node
from face_detection.face_detection_implementation import FaceDetectionNode


def main(args=None):
    sys.exit(run_node(FaceDetectionNode, args))


if __name__ == '__main__':
    main()

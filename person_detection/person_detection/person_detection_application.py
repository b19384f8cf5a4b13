"""Entry point of the person_detection node: start it, spin it, stop it."""

import sys

from dec_common.node_runner import run_node
from person_detection.person_detection_implementation import PersonDetectionNode


def main(args=None):
    sys.exit(run_node(PersonDetectionNode, args))


if __name__ == '__main__':
    main()

"""Entry point of the ros4hri_bridge node: start it, spin it, stop it."""

import sys

from dec_common.node_runner import run_node
from hri_bridge.hri_bridge_implementation import HriBridgeNode


def main(args=None):
    sys.exit(run_node(HriBridgeNode, args))


if __name__ == '__main__':
    main()

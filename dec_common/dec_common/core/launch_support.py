"""What the robot launch files decide, as plain functions and data that can be tested
without ROS 2 launch (which exists only on machines with a ROS install); a launch file only
turns `NodeLaunch`es into launch_ros Nodes. Parameters as params files set them, respawns,
and the environment the nodes need; the drivers are core/drivers.py's.
"""

import os
from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence, Tuple, Union

import yaml

from dec_common.core import exit_codes

NAOQI_PORT = 9559


@dataclass(frozen=True)
class NodeLaunch:
    package: str
    executable: str
    name: str
    namespace: str = ''
    # parameter files and dictionaries, later ones overriding earlier ones
    parameters: Tuple[Union[str, Dict[str, object]], ...] = field(default_factory=tuple)
    remappings: Tuple[Tuple[str, str], ...] = ()     # (from, to) topic names


def parse_flag(name: str, text: str) -> bool:
    """A launch argument's 'true' / 'false'; ValueError naming the argument otherwise."""
    value = str(text).strip().lower()
    if value not in ('true', 'false'):
        raise ValueError(f"launch argument '{name}' must be true or false, not {text!r}")
    return value == 'true'


def configured(params_files: Sequence[str], node_name: str, name: str) -> Optional[str]:
    """Parameter `name` of `node_name` as its params files set it (later files win, the
    node's own group over `/**`), None when unset."""
    value = None
    for params_file in params_files:
        with open(params_file) as stream:
            groups = yaml.safe_load(stream) or {}
        for key in ('/**', node_name, f'/{node_name}'):
            setting = (groups.get(key) or {}).get('ros__parameters', {}).get(name)
            value = value if setting is None else str(setting)
    return value


# dec_common.node_runner's exit codes: 0 after a clean stop, 1 when start-up failed (bad
# configuration, a missing model; the node printed why). Anything else -- killed by a signal
# (negative), or another code -- is a crash at run time.
# Humble's launch has no respawn_max_retries: the respawns of one node in one launch, so that
# a node crashing on every start is not restarted for ever.
MAX_RESPAWNS = 5


def respawn_decision(returncode: int, respawns_so_far: int,
                     max_respawns: int = MAX_RESPAWNS) -> Tuple[bool, str]:
    """Whether a node process that exited with `returncode` is started again, and why."""
    if returncode == exit_codes.STOPPED:
        return False, 'stopped cleanly; not restarted'
    if returncode == exit_codes.STARTUP_FAILED:
        return False, ('start-up failed (exit code 1, the reason is above); not restarted: '
                       'fix the configuration or model and launch again')
    cause = f'killed by signal {-returncode}' if returncode < 0 else f'exit code {returncode}'
    if respawns_so_far >= max_respawns:
        return False, f'crashed ({cause}) after {respawns_so_far} restarts; not restarted again'
    return True, f'crashed ({cause}); restart {respawns_so_far + 1} of {max_respawns}'


def fastdds_profile(share_dir: str) -> str:
    """FASTDDS_DEFAULT_PROFILES_FILE for the nodes: the user's, else the workspace's profile
    with shared-memory segments large enough for camera images."""
    return os.environ.get('FASTDDS_DEFAULT_PROFILES_FILE',
                          os.path.join(share_dir, 'config', 'fastdds_profile.xml'))

"""The whole stack in one process, each node on an executor thread of its own (like an rclpy
component container): where there is no `ros2 launch`, and on the robot to save memory.

    launch_all [--nodes all|a,b,...] [--camera C] [--audio-topic T] [--autostart false]
               [--driver-layout stack|readme]
               [--person-params F] [--face-params F] [--speech-params F] [--ros-args ...]

Each node gets `--ros-args -r __node:=<name> --params-file <its file> -p <overrides>` as its
own arguments, so its parameters are read exactly as by a separate process (node-name keys,
`/**`); the arguments after the options are global, as for any node. Each node is configured
and activated in turn, as `ros2 run` does (`--autostart false` leaves them all unconfigured
for a lifecycle manager, over the params files). Stops cleanly on Ctrl-C and SIGTERM; a node
that fails at start-up is named. No driver is started: `--driver-layout readme` remaps the
nodes to drivers started as their READMEs say (dec_common.core.drivers).
"""

import argparse
import functools
import importlib
import json
import sys
from dataclasses import replace
from typing import Callable, Dict, List, Optional, Sequence

from ament_index_python.packages import get_package_share_directory

from dec_common.core.drivers import DRIVER_LAYOUTS
from dec_common.core.launch_support import NodeLaunch
from dec_common.managed_node import ManagedNode
from dec_common.node_runner import run_nodes
from launch_all.core.stack import CONFIG_FILES, NODES_BY_NAME, chosen_nodes, stack_plan


def node_arguments(launch: NodeLaunch) -> List[str]:
    """The node's own command-line arguments for its parameter files and overrides."""
    arguments = ['--ros-args', '-r', f'__node:={launch.name}']
    arguments += [item for source, target in launch.remappings
                  for item in ('-r', f'{source}:={target}')]
    for parameters in launch.parameters:
        if isinstance(parameters, dict):
            # JSON is YAML, which is how `-p name:=value` values are read
            arguments += [item for name, value in parameters.items()
                          for item in ('-p', f'{name}:={json.dumps(value)}')]
        else:
            arguments += ['--params-file', parameters]
    return arguments


def node_factories(plan: Sequence[NodeLaunch]) -> Dict[str, Callable[[], ManagedNode]]:
    factories = {}
    for launch in plan:
        module, class_name = NODES_BY_NAME[launch.name].node_class.split(':')
        node_class = getattr(importlib.import_module(module), class_name)
        factories[launch.name] = functools.partial(node_class,
                                                   cli_args=node_arguments(launch))
    return factories


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='launch_all', description=__doc__.split('\n\n')[0])
    parser.add_argument('--nodes', default='all',
                        help=f'comma-separated, in any order (default all: '
                             f'{",".join(NODES_BY_NAME)})')
    parser.add_argument('--camera', default='',
                        help="camera of both vision nodes (default: person params' camera)")
    parser.add_argument('--audio-topic', default='',
                        help="audio topic of both speech nodes (default: speech params' one)")
    parser.add_argument('--autostart', choices=('true', 'false'), default='true',
                        help='configure and activate every node at start-up (default true); '
                             'false: they wait unconfigured for ros2 lifecycle set')
    parser.add_argument('--driver-layout', choices=DRIVER_LAYOUTS, default='stack',
                        help='readme: the drivers were started as their READMEs say (the '
                             "nodes are remapped to their topics); default stack: the stack's "
                             'driver launch')
    for argument, (package, file_name) in CONFIG_FILES.items():
        parser.add_argument('--' + argument.replace('_', '-'), dest=argument,
                            action='append', default=[],
                            help=f'{package} parameters (repeatable, later files override '
                                 f'earlier ones; default: its {file_name})')
    return parser.parse_args(argv)


def main(args: Optional[List[str]] = None) -> None:
    argv = sys.argv[1:] if args is None else args
    split = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    options, ros_args = parse_args(argv[:split]), argv[split:]
    params_files = {argument: getattr(options, argument) or
                    [f'{get_package_share_directory(package)}/config/{file_name}']
                    for argument, (package, file_name) in CONFIG_FILES.items()}
    try:
        plan = stack_plan(params_files, chosen_nodes(options.nodes), options.camera,
                          launch_camera='false', audio_topic=options.audio_topic,
                          driver_layout=options.driver_layout)
    except (ValueError, OSError) as error:
        print(f'start-up failed: {error}', file=sys.stderr, flush=True)
        sys.exit(1)
    autostart = {'autostart': options.autostart == 'true'}
    plan = [replace(launch, parameters=(*launch.parameters, autostart)) for launch in plan]
    sys.exit(run_nodes(node_factories(plan), ['launch_all', *ros_args]))


if __name__ == '__main__':
    main()

"""The launch actions every launch file uses (imported by them only: needs launch_ros).

Respawn: Humble's launch restarts a `respawn=True` node after every exit, for ever (it has no
respawn_max_retries); here a node that crashed is started again, a bounded number of times,
and a node that failed start-up is not (launch_support.respawn_decision).

Lifecycle: every stack node gets the launch argument `autostart` (default true) as its
parameter of that name, over its params file's; autostart:=false leaves them unconfigured for
a lifecycle manager (dec_common.managed_node).

The ros2 daemon: `ros2 node list` and the other ros2 commands ask it; where none runs, the
first command starts one and answers from its own 0.5 s of discovery, which here takes up to
about 3 s per node, so it lists only some nodes. Started with the launch, the daemon has been
discovering since the nodes started.
"""

import shutil
from typing import List

from ament_index_python.packages import PackageNotFoundError, get_package_prefix
from launch.actions import (DeclareLaunchArgument, ExecuteProcess, LogInfo,
                            RegisterEventHandler, TimerAction)
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from dec_common.core import drivers
from dec_common.core.drivers import DRIVER_LAYOUTS, NO_PASSWORD, RobotConnection
from dec_common.core.launch_support import NAOQI_PORT, NodeLaunch, respawn_decision

RESPAWN_DELAY_S = 2.0


# The launch arguments of the drivers, in every launch file that can start one
DRIVER_ARGUMENTS = (
    ('robot_ip', '', "Pepper's address: naoqi_driver starts for its cameras (camera: pepper) "
                     'and its microphones'),
    ('robot_port', str(NAOQI_PORT), "Pepper's NAOqi port"),
    ('network_interface', 'eth0', 'the network interface that reaches Pepper'),
    ('password', NO_PASSWORD, "Pepper's password: NAOqi 2.9 and later (naoqi_driver's own "
                              'argument)'),
    ('driver_layout', 'stack', f'{" or ".join(DRIVER_LAYOUTS)}: readme when you started a '
                               "driver as its own README says (the stack's nodes are remapped "
                               'to its topics)'),
)


def driver_arguments() -> List[DeclareLaunchArgument]:
    return [DeclareLaunchArgument(name, default_value=default, description=description)
            for name, default, description in DRIVER_ARGUMENTS]


def robot_connection(context) -> RobotConnection:
    return drivers.robot_connection({name: LaunchConfiguration(name).perform(context)
                                     for name, _, _ in DRIVER_ARGUMENTS})


def driver_layout(context) -> str:
    return LaunchConfiguration('driver_layout').perform(context)


def node_action(launch: NodeLaunch, *overrides: dict) -> Node:
    """A Node action; a driver whose package is not installed fails the launch saying what
    to install or which argument does without it."""
    if launch.package in drivers.DRIVER_PACKAGES:
        try:
            get_package_prefix(launch.package)
        except PackageNotFoundError:
            raise RuntimeError(drivers.missing_driver(launch.package)) from None
    return Node(package=launch.package, executable=launch.executable, name=launch.name,
                namespace=launch.namespace, parameters=[*launch.parameters, *overrides],
                remappings=list(launch.remappings), output='screen')


def autostart_argument() -> DeclareLaunchArgument:
    return DeclareLaunchArgument(
        'autostart', default_value='true',
        description='configure and activate the nodes at start-up; false: they wait '
                    'unconfigured for `ros2 lifecycle set <node> configure` (or a manager)')


def respawning_node(launch: NodeLaunch, respawns_so_far: int = 0) -> List:
    """The actions that start `launch` (a node of the stack, with the autostart argument)
    and, after a crash, a fresh copy of it; the Node action last (an OnProcessStart can
    target it)."""
    node = node_action(launch, {'autostart': LaunchConfiguration('autostart')})

    def on_exit(event, context):
        if context.is_shutdown:     # stopped with the launch
            return None
        respawn, reason = respawn_decision(event.returncode, respawns_so_far)
        message = LogInfo(msg=f'[{launch.name}] {reason}')
        if not respawn:
            return [message]
        return [message, TimerAction(period=RESPAWN_DELAY_S,
                                     actions=respawning_node(launch, respawns_so_far + 1))]

    return [RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit,
                                               handle_once=True)),
            node]


def ros2_daemon_start() -> List:
    """`ros2 daemon start` (a no-op when one runs); nothing where ros2 is not installed."""
    ros2 = shutil.which('ros2')
    return [ExecuteProcess(cmd=[ros2, 'daemon', 'start'], name='ros2_daemon_start',
                           output='log')] if ros2 else []

"""What face_detection_launch_robot.launch.py starts, decided without launch imports.

The camera comes from face_detection_configuration.yaml (spec: read at launch time). In
order: the camera driver when `launch_camera` is true and the camera has one
(dec_common.core.drivers), then person_detection (given the same camera, so both nodes read
the same topics), then face_detection, which the launch file starts once person_detection's
process is up. Both are remapped to a camera driver the stack does not start (`driver_layout`).
"""

from pathlib import Path
from typing import List, Union


from dec_common.core.drivers import RobotConnection, driver_plan
from dec_common.core.launch_support import NodeLaunch, configured, parse_flag

DEFAULT_CAMERA = 'realsense'


def configured_camera(face_config: Union[str, Path]) -> str:
    """The `camera` of the face_detection group (or the /** group) of a params file."""
    return configured([str(face_config)], 'face_detection', 'camera') or DEFAULT_CAMERA


def launch_plan(face_config: Union[str, Path], person_config: Union[str, Path],
                launch_camera: str = 'true', launch_person_detection: str = 'true',
                robot: RobotConnection = RobotConnection(),
                driver_layout: str = 'stack') -> List[NodeLaunch]:
    """The nodes to start, in order. ValueError names a bad launch argument."""
    camera = configured_camera(face_config)
    drivers = driver_plan(camera, parse_flag('launch_camera', launch_camera), False, robot,
                          driver_layout)
    nodes = list(drivers.drivers)
    if parse_flag('launch_person_detection', launch_person_detection):
        nodes.append(NodeLaunch('person_detection', 'person_detection', 'person_detection',
                                parameters=(str(person_config), {'camera': camera}),
                                remappings=drivers.remappings))
    nodes.append(NodeLaunch('face_detection', 'face_detection', 'face_detection',
                            parameters=(str(face_config),), remappings=drivers.remappings))
    return nodes

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dec_bags</name>
  <version>0.1.0</version>
  <description>Bag tooling of the workspace: test-scene generation with ground truth, MCAP playback (lock-step or timed), recording, replay through the nodes, scoring, soak; without rosbag2 (rosbags).</description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa perception team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>dec_interfaces</exec_depend>
  <exec_depend>dec_common</exec_depend>
  <exec_depend>launch_all</exec_depend>
  <exec_depend>speech_event</exec_depend>
  <exec_depend>naoqi_bridge_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

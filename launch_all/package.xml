<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>launch_all</name>
  <version>0.1.0</version>
  <description>Launches the whole CSSR4Africa perception stack.</description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa perception team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>dec_common</exec_depend>
  <exec_depend>person_detection</exec_depend>
  <exec_depend>face_detection</exec_depend>
  <exec_depend>speech_event</exec_depend>
  <exec_depend>hri_bridge</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hri_bridge</name>
  <version>0.1.0</version>
  <description>Optional ROS4HRI (REP-155) output: the stack's faces, person tracks and persons under /humans.</description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa perception team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>dec_interfaces</exec_depend>
  <exec_depend>dec_common</exec_depend>
  <exec_depend>hri_msgs</exec_depend>
  <exec_depend>person_detection</exec_depend>
  <exec_depend>face_detection</exec_depend>
  <exec_depend>speech_event</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

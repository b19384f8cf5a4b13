<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>face_detection</name>
  <version>0.1.0</version>
  <description>Face and mutual gaze detection and localization (D4.2.2): faces, head pose, mutual gaze, faces tied to person tracks.</description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa perception team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>dec_interfaces</exec_depend>
  <exec_depend>dec_common</exec_depend>
  <exec_depend>person_detection</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

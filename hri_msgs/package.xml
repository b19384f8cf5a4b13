<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hri_msgs</name>
  <version>0.1.0</version>
  <description>A subset of ROS4HRI's hri_msgs (REP-155): IdsList and NormalizedRegionOfInterest2D, with the upstream names and fields (https://github.com/ros4hri/hri_msgs, BSD licence, Séverin Lemaignan / PAL Robotics), for machines where the upstream package is not installed. On a ROS install with the upstream hri_msgs, use that one instead.</description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa perception team</maintainer>
  <license>BSD</license>
  <url type="repository">https://github.com/ros4hri/hri_msgs</url>
  <author email="severin.lemaignan@pal-robotics.com">Séverin Lemaignan (upstream message definitions)</author>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

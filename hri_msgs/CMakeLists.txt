cmake_minimum_required(VERSION 3.8)
project(hri_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

# The subset of upstream ros4hri/hri_msgs that hri_bridge publishes, with the upstream
# names and fields, so that consumers built against the real hri_msgs read them.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/IdsList.msg"
  "msg/NormalizedRegionOfInterest2D.msg"
  "msg/LiveSpeech.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()

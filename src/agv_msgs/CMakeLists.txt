cmake_minimum_required(VERSION 3.0.2)
project(agv_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)

add_message_files(FILES
  WheelTicks.msg
  MarkerObservation.msg
  DeviceDetection.msg
  DeviceDetectionArray.msg
  LandmarkObservation.msg
  LandmarkObservationArray.msg
  ControlState.msg
)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)

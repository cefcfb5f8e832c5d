cmake_minimum_required(VERSION 3.0.2)
project(agv_bt)

find_package(catkin REQUIRED COMPONENTS dynamic_reconfigure)
catkin_python_setup()
# cfg/*.cfg import agv_bt.params (the schema) and read config/bt.yaml
generate_dynamic_reconfigure_options(cfg/Bt.cfg cfg/BtPid.cfg)
catkin_package()

file(GLOB NODE_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*)
if(NODE_SCRIPTS)
  catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/*.test)
  foreach(T ${ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()

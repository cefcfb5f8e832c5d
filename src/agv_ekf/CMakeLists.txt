cmake_minimum_required(VERSION 3.0.2)
project(agv_ekf)

find_package(catkin REQUIRED COMPONENTS dynamic_reconfigure)
catkin_python_setup()
# cfg/Ekf.cfg imports agv_ekf.params (the schema) and reads config/ekf.yaml
generate_dynamic_reconfigure_options(cfg/Ekf.cfg)
# regenerate also when the schema (params.py, agv_common's schema.py) or the YAML changes, not only the .cfg
set(_schema_sources ${PROJECT_SOURCE_DIR}/config/ekf.yaml ${PROJECT_SOURCE_DIR}/src/${PROJECT_NAME}/params.py)
if(DEFINED agv_common_SOURCE_DIR)
  list(APPEND _schema_sources ${agv_common_SOURCE_DIR}/src/agv_common/schema.py)
endif()
foreach(_cfg Ekf)
  add_custom_command(OUTPUT ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_INCLUDE_DESTINATION}/${_cfg}Config.h APPEND
                     DEPENDS ${_schema_sources})
endforeach()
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

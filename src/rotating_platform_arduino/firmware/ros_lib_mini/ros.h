// Minimal rosserial client (the ros_lib API subset the platform sketch uses), written from the
// rosserial "rev 1" wire protocol description in FIRMWARE.md. Selected by the firmware Makefile
// when no generated ros_lib (rosserial_arduino make_libraries.py) is given with ROS_LIB_DIR=...
#ifndef ROS_LIB_MINI_ROS_H
#define ROS_LIB_MINI_ROS_H

#include "ros/node_handle.h"
#include "ArduinoHardware.h"

#ifndef ROS_MINI_MAX_SUBSCRIBERS
#define ROS_MINI_MAX_SUBSCRIBERS 25   // as ros_lib: subscriber ids 100.., publisher ids 125..
#endif
#ifndef ROS_MINI_MAX_PUBLISHERS
#define ROS_MINI_MAX_PUBLISHERS 25
#endif
#ifndef ROS_MINI_INPUT_SIZE
#define ROS_MINI_INPUT_SIZE 160       // bytes: largest frame payload the device accepts
#endif
#ifndef ROS_MINI_OUTPUT_SIZE
#define ROS_MINI_OUTPUT_SIZE 160      // bytes: largest frame the device sends
#endif

namespace ros {
typedef NodeHandle_<ArduinoHardware, ROS_MINI_MAX_SUBSCRIBERS, ROS_MINI_MAX_PUBLISHERS,
                    ROS_MINI_INPUT_SIZE, ROS_MINI_OUTPUT_SIZE> NodeHandle;
}  // namespace ros

#endif

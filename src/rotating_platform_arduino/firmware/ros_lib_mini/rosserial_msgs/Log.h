// rosserial_msgs/Log: uint8 level, string msg.
#ifndef ROS_LIB_MINI_LOG_H
#define ROS_LIB_MINI_LOG_H

#include "ros/msg.h"

namespace rosserial_msgs {

class Log : public ros::Msg {
 public:
  enum { ROSDEBUG = 0, INFO = 1, WARN = 2, ERROR = 3, FATAL = 4 };
  uint8_t level;
  const char* msg;
  Log() : level(0), msg("") {}
  int serialize(unsigned char* out) const override {
    out[0] = level;
    return 1 + put_string(out + 1, msg);
  }
  int deserialize(unsigned char*) override { return 0; }
  const char* getType() override { return "rosserial_msgs/Log"; }
  const char* getMD5() override { return ""; }  // reserved topic: md5 never sent
};

}  // namespace rosserial_msgs

#endif

// std_msgs/Time: time data (uint32 sec, uint32 nsec).
#ifndef ROS_LIB_MINI_STD_MSGS_TIME_H
#define ROS_LIB_MINI_STD_MSGS_TIME_H

#include "ros/msg.h"
#include "ros/time.h"

namespace std_msgs {

class Time : public ros::Msg {
 public:
  ros::Time data;
  int serialize(unsigned char* outbuffer) const override {
    put_u32(outbuffer, data.sec);
    put_u32(outbuffer + 4, data.nsec);
    return 8;
  }
  int deserialize(unsigned char* inbuffer) override {
    data.sec = get_u32(inbuffer);
    data.nsec = get_u32(inbuffer + 4);
    return 8;
  }
  const char* getType() override { return "std_msgs/Time"; }
  const char* getMD5() override { return "cd7166c74c552c311fbcc2fe5a7bc289"; }
};

}  // namespace std_msgs

#endif

// std_msgs/Float32: float32 data.
#ifndef ROS_LIB_MINI_STD_MSGS_FLOAT32_H
#define ROS_LIB_MINI_STD_MSGS_FLOAT32_H

#include "ros/msg.h"

namespace std_msgs {

class Float32 : public ros::Msg {
 public:
  typedef float _data_type;
  _data_type data;
  Float32() : data(0) {}
  int serialize(unsigned char* outbuffer) const override { return put_float(outbuffer, data); }
  int deserialize(unsigned char* inbuffer) override {
    data = get_float(inbuffer);
    return 4;
  }
  const char* getType() override { return "std_msgs/Float32"; }
  const char* getMD5() override { return "73fcbf46b49191e672908e50842a83d4"; }
};

}  // namespace std_msgs

#endif

// std_msgs/Header: uint32 seq, time stamp, string frame_id (fields and types as ros_lib's).
#ifndef ROS_LIB_MINI_STD_MSGS_HEADER_H
#define ROS_LIB_MINI_STD_MSGS_HEADER_H

#include "ros/msg.h"
#include "ros/time.h"

namespace std_msgs {

class Header : public ros::Msg {
 public:
  typedef uint32_t _seq_type;
  _seq_type seq;
  ros::Time stamp;
  typedef const char* _frame_id_type;
  _frame_id_type frame_id;
  Header() : seq(0), stamp(), frame_id("") {}
  int serialize(unsigned char* outbuffer) const override {
    int n = put_u32(outbuffer, seq);
    n += put_u32(outbuffer + n, stamp.sec);
    n += put_u32(outbuffer + n, stamp.nsec);
    return n + put_string(outbuffer + n, frame_id);
  }
  int deserialize(unsigned char*) override { return 0; }   // the sketch only sends headers
  const char* getType() override { return "std_msgs/Header"; }
  const char* getMD5() override { return "2176decaecbce78abc3b96ef049fabed"; }
};

}  // namespace std_msgs

#endif

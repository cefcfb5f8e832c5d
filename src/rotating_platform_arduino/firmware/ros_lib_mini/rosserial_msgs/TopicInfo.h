// rosserial_msgs/TopicInfo and the reserved topic ids of the rosserial protocol.
#ifndef ROS_LIB_MINI_TOPIC_INFO_H
#define ROS_LIB_MINI_TOPIC_INFO_H

#include "ros/msg.h"

namespace rosserial_msgs {

class TopicInfo : public ros::Msg {
 public:
  enum {
    ID_PUBLISHER = 0,
    ID_SUBSCRIBER = 1,
    ID_SERVICE_SERVER = 2,
    ID_SERVICE_CLIENT = 4,
    ID_PARAMETER_REQUEST = 6,
    ID_LOG = 7,
    ID_TIME = 10,
    ID_TX_STOP = 11
  };
  uint16_t topic_id;
  const char* topic_name;
  const char* message_type;
  const char* md5sum;
  int32_t buffer_size;
  TopicInfo() : topic_id(0), topic_name(""), message_type(""), md5sum(""), buffer_size(0) {}
  int serialize(unsigned char* out) const override {
    int n = 0;
    out[n++] = (unsigned char)(topic_id & 0xFF);
    out[n++] = (unsigned char)(topic_id >> 8);
    n += put_string(out + n, topic_name);
    n += put_string(out + n, message_type);
    n += put_string(out + n, md5sum);
    n += put_u32(out + n, (uint32_t)buffer_size);
    return n;
  }
  int deserialize(unsigned char*) override { return 0; }  // the device never receives one
  const char* getType() override { return "rosserial_msgs/TopicInfo"; }
  const char* getMD5() override { return ""; }  // reserved topic: md5 never sent
};

}  // namespace rosserial_msgs

#endif

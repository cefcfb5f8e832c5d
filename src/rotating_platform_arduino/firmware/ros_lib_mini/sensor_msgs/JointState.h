// sensor_msgs/JointState: Header header, string[] name, float64[] position, velocity, effort.
// Fields as ros_lib generates them (name_length + char** name, position_length + double* position,
// ...; on AVR double is a 4-byte float, sent as an 8-byte IEEE double). Publish only here.
#ifndef ROS_LIB_MINI_SENSOR_MSGS_JOINTSTATE_H
#define ROS_LIB_MINI_SENSOR_MSGS_JOINTSTATE_H

#include "ros/msg.h"
#include "std_msgs/Header.h"

namespace sensor_msgs {

class JointState : public ros::Msg {
 public:
  typedef std_msgs::Header _header_type;
  _header_type header;
  uint32_t name_length;
  typedef char* _name_type;
  _name_type* name;
  uint32_t position_length;
  typedef double _position_type;
  _position_type* position;
  uint32_t velocity_length;
  typedef double _velocity_type;
  _velocity_type* velocity;
  uint32_t effort_length;
  typedef double _effort_type;
  _effort_type* effort;

  JointState()
      : header(), name_length(0), name(0), position_length(0), position(0), velocity_length(0), velocity(0),
        effort_length(0), effort(0) {}

  int serialize(unsigned char* outbuffer) const override {
    int n = header.serialize(outbuffer);
    n += put_u32(outbuffer + n, name_length);
    for (uint32_t i = 0; i < name_length; ++i) n += put_string(outbuffer + n, name[i]);
    n += put_array(outbuffer + n, position_length, position);
    n += put_array(outbuffer + n, velocity_length, velocity);
    return n + put_array(outbuffer + n, effort_length, effort);
  }
  int deserialize(unsigned char*) override { return 0; }
  const char* getType() override { return "sensor_msgs/JointState"; }
  const char* getMD5() override { return "3066dcd76a6cfaef579bd0f34173e9fd"; }

 private:
  static int put_array(unsigned char* out, uint32_t length, const double* values) {
    int n = put_u32(out, length);
    for (uint32_t i = 0; i < length; ++i) n += put_float64(out + n, (float)values[i]);
    return n;
  }
};

}  // namespace sensor_msgs

#endif

// Base class of serialisable messages (ROS1 serialisation, little-endian), as ros_lib's ros::Msg.
#ifndef ROS_LIB_MINI_MSG_H
#define ROS_LIB_MINI_MSG_H

#include <stdint.h>
#include <string.h>

namespace ros {

class Msg {
 public:
  virtual int serialize(unsigned char* outbuffer) const = 0;
  virtual int deserialize(unsigned char* inbuffer) = 0;
  virtual const char* getType() = 0;
  virtual const char* getMD5() = 0;

  // Little-endian helpers shared by the message classes.
  static int put_u32(unsigned char* out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out[i] = (unsigned char)(v >> (8 * i));
    return 4;
  }
  static uint32_t get_u32(const unsigned char* in) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | in[i];
    return v;
  }
  static int put_string(unsigned char* out, const char* s) {
    uint32_t n = (uint32_t)strlen(s);
    put_u32(out, n);
    memcpy(out + 4, s, n);
    return 4 + (int)n;
  }
  static int put_float(unsigned char* out, float f) {
    uint32_t u;
    memcpy(&u, &f, 4);
    return put_u32(out, u);
  }
  static float get_float(const unsigned char* in) {
    uint32_t u = get_u32(in);
    float f;
    memcpy(&f, &u, 4);
    return f;
  }
};

}  // namespace ros

#endif

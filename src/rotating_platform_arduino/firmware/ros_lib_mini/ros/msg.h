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
  // float64 on the wire from a 4-byte AVR double/float, as ros_lib's serializeAvrFloat64: the float's
  // sign, exponent (bias 127 -> 1023) and 23-bit mantissa (<< 29) as an IEEE 754 double; zero and
  // subnormals become 0, infinities and NaN keep their class.
  static int put_float64(unsigned char* out, float f) {
    uint32_t u;
    memcpy(&u, &f, 4);
    uint32_t sign = u >> 31, exp = (u >> 23) & 0xFF, mant = u & 0x7FFFFF;
    uint32_t hi, lo;
    if (exp == 0) {
      hi = sign << 31;
      lo = 0;
    } else {
      uint32_t exp64 = (exp == 0xFF) ? 0x7FF : exp - 127 + 1023;
      hi = (sign << 31) | (exp64 << 20) | (mant >> 3);
      lo = mant << 29;
    }
    put_u32(out, lo);
    put_u32(out + 4, hi);
    return 8;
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

// ros::Time (uint32 sec, uint32 nsec), as ros_lib.
#ifndef ROS_LIB_MINI_TIME_H
#define ROS_LIB_MINI_TIME_H

#include <stdint.h>

namespace ros {

class Time {
 public:
  uint32_t sec;
  uint32_t nsec;
  Time() : sec(0), nsec(0) {}
  Time(uint32_t s, uint32_t n) : sec(s), nsec(n) { normalize(); }
  double toSec() const { return (double)sec + 1e-9 * (double)nsec; }
  void normalize() {
    sec += nsec / 1000000000UL;
    nsec %= 1000000000UL;
  }
  // Adds a duration in milliseconds (the device's millis() arithmetic).
  Time& addMillis(uint32_t ms) {
    sec += ms / 1000UL;
    nsec += (ms % 1000UL) * 1000000UL;
    normalize();
    return *this;
  }
};

}  // namespace ros

#endif

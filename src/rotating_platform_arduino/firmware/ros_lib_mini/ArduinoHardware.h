// Serial port wrapper with the ros_lib ArduinoHardware interface (setBaud/getBaud/init/read/write/time).
#ifndef ROS_LIB_MINI_ARDUINO_HARDWARE_H
#define ROS_LIB_MINI_ARDUINO_HARDWARE_H

#include <Arduino.h>

class ArduinoHardware {
 public:
  ArduinoHardware() : iostream(&Serial), baud_(57600) {}
  void setBaud(long baud) { baud_ = baud; }
  long getBaud() { return baud_; }
  void init() { iostream->begin(baud_); }
  int read() { return iostream->read(); }
  void write(uint8_t* data, int length) { iostream->write(data, length); }
  unsigned long time() { return millis(); }

 protected:
  HardwareSerial* iostream;
  long baud_;
};

#endif

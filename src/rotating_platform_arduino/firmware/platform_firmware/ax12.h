// Dynamixel AX-12A protocol 1.0 driver over a half-duplex 74LS241 buffer (FIRMWARE.md).
// Instruction: FF FF ID LEN INST P1..Pn CHK, LEN = n + 2, CHK = ~(ID + LEN + INST + sum P).
// Status:      FF FF ID LEN ERR P1..Pn CHK.
#ifndef PLATFORM_FIRMWARE_AX12_H
#define PLATFORM_FIRMWARE_AX12_H

#include <Arduino.h>

namespace ax12 {

enum Instruction { INST_PING = 0x01, INST_READ = 0x02, INST_WRITE = 0x03 };
enum Address { TORQUE_ENABLE = 0x18, GOAL_POSITION = 0x1E, MOVING_SPEED = 0x20, PRESENT_POSITION = 0x24 };

// Result of one transaction: OK, or why it failed. The servo's own ERR byte is kept apart.
enum Result { OK = 0, TIMEOUT = -1, BAD_CHECKSUM = -2, BAD_PACKET = -3 };

const uint8_t MAX_PARAMS = 8;  // largest parameter block sent or read

uint8_t checksum(const uint8_t* bytes, uint8_t n);

class Driver {
 public:
  Driver(HardwareSerial& port, uint8_t dir_pin, unsigned long timeout_us);
  void begin(unsigned long baud);
  Result ping(uint8_t id);
  Result write(uint8_t id, uint8_t address, const uint8_t* data, uint8_t n);
  Result read(uint8_t id, uint8_t address, uint8_t n, uint8_t* out);
  // Goal Position and Moving Speed in one WRITE_DATA at 0x1E (4 bytes, little-endian).
  Result writeGoal(uint8_t id, uint16_t position, uint16_t speed);
  Result readPosition(uint8_t id, uint16_t* position);
  uint8_t servoError() const { return servo_error_; }

 private:
  void send(uint8_t id, uint8_t instruction, const uint8_t* params, uint8_t n);
  Result receive(uint8_t id, uint8_t* params, uint8_t n);
  int readByte(unsigned long start_us);

  HardwareSerial& port_;
  uint8_t dir_pin_;
  unsigned long timeout_us_;
  uint8_t servo_error_;
};

}  // namespace ax12

#endif

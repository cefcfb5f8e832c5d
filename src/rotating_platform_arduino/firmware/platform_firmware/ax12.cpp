// Dynamixel AX-12A protocol 1.0 driver (see ax12.h).
#include "ax12.h"

namespace ax12 {

uint8_t checksum(const uint8_t* bytes, uint8_t n) {
  uint8_t sum = 0;
  for (uint8_t i = 0; i < n; ++i) sum += bytes[i];
  return (uint8_t)~sum;
}

Driver::Driver(HardwareSerial& port, uint8_t dir_pin, unsigned long timeout_us)
    : port_(port), dir_pin_(dir_pin), timeout_us_(timeout_us), servo_error_(0) {}

void Driver::begin(unsigned long baud) {
  pinMode(dir_pin_, OUTPUT);
  digitalWrite(dir_pin_, LOW);  // receive: bus -> RX1
  port_.begin(baud);
}

// TX enable, packet out, flush() until the last stop bit has left (TXC), then back to RX.
void Driver::send(uint8_t id, uint8_t instruction, const uint8_t* params, uint8_t n) {
  uint8_t packet[MAX_PARAMS + 6];
  packet[0] = 0xFF;
  packet[1] = 0xFF;
  packet[2] = id;
  packet[3] = n + 2;
  packet[4] = instruction;
  for (uint8_t i = 0; i < n; ++i) packet[5 + i] = params[i];
  packet[5 + n] = checksum(packet + 2, n + 3);
  while (port_.available() > 0) port_.read();  // stale bytes from an earlier, late reply
  digitalWrite(dir_pin_, HIGH);
  port_.write(packet, n + 6);
  port_.flush();
  digitalWrite(dir_pin_, LOW);
}

int Driver::readByte(unsigned long start_us) {
  while (port_.available() <= 0) {
    if (micros() - start_us > timeout_us_) return -1;
  }
  return port_.read();
}

// Status packet parser: skips leading 0xFF, checks id, length and checksum.
Result Driver::receive(uint8_t id, uint8_t* params, uint8_t n) {
  unsigned long start = micros();
  uint8_t header[3];  // id, len, err
  int b;
  uint8_t ff = 0;
  while (ff < 2) {
    if ((b = readByte(start)) < 0) return TIMEOUT;
    ff = (b == 0xFF) ? ff + 1 : 0;
  }
  do {
    if ((b = readByte(start)) < 0) return TIMEOUT;
  } while (b == 0xFF);
  header[0] = (uint8_t)b;
  for (uint8_t i = 1; i < 3; ++i) {
    if ((b = readByte(start)) < 0) return TIMEOUT;
    header[i] = (uint8_t)b;
  }
  if (header[0] != id || header[1] != n + 2) return BAD_PACKET;
  uint8_t sum = header[0] + header[1] + header[2];
  for (uint8_t i = 0; i < n; ++i) {
    if ((b = readByte(start)) < 0) return TIMEOUT;
    params[i] = (uint8_t)b;
    sum += params[i];
  }
  if ((b = readByte(start)) < 0) return TIMEOUT;
  if ((uint8_t)~sum != (uint8_t)b) return BAD_CHECKSUM;
  servo_error_ = header[2];
  return OK;
}

Result Driver::ping(uint8_t id) {
  send(id, INST_PING, 0, 0);
  return receive(id, 0, 0);
}

Result Driver::write(uint8_t id, uint8_t address, const uint8_t* data, uint8_t n) {
  uint8_t params[MAX_PARAMS];
  if (n + 1 > MAX_PARAMS) return BAD_PACKET;
  params[0] = address;
  for (uint8_t i = 0; i < n; ++i) params[1 + i] = data[i];
  send(id, INST_WRITE, params, n + 1);
  return receive(id, 0, 0);
}

Result Driver::read(uint8_t id, uint8_t address, uint8_t n, uint8_t* out) {
  uint8_t params[2] = {address, n};
  if (n > MAX_PARAMS) return BAD_PACKET;
  send(id, INST_READ, params, 2);
  return receive(id, out, n);
}

Result Driver::writeGoal(uint8_t id, uint16_t position, uint16_t speed) {
  uint8_t data[4] = {(uint8_t)(position & 0xFF), (uint8_t)(position >> 8), (uint8_t)(speed & 0xFF),
                     (uint8_t)(speed >> 8)};
  return write(id, GOAL_POSITION, data, 4);
}

Result Driver::readPosition(uint8_t id, uint16_t* position) {
  uint8_t data[2];
  Result r = read(id, PRESENT_POSITION, 2, data);
  if (r == OK) *position = (uint16_t)data[0] | ((uint16_t)data[1] << 8);
  return r;
}

}  // namespace ax12

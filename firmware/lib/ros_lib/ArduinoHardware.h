// The node handle's serial port and clock on an Arduino (same interface as rosserial_arduino).
#ifndef AUTOCHARGE_ARDUINO_HARDWARE_H_
#define AUTOCHARGE_ARDUINO_HARDWARE_H_

#include <Arduino.h>

class ArduinoHardware
{
public:
  ArduinoHardware() : baud_(57600) {}  // [baud] rosserial's default

  void setBaud(long baud) { baud_ = baud; }
  long getBaud() { return baud_; }
  void init() { Serial.begin(baud_); }
  int read() { return Serial.read(); }  // -1 when nothing is waiting
  void write(uint8_t *data, int length) { Serial.write(data, (size_t)length); }
  unsigned long time() { return millis(); }  // [ms] since boot

private:
  long baud_;
};

#endif

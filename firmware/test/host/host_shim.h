// What the host Arduino stand-in (Arduino.h) records and what the driver feeds it.
#ifndef AUTOCHARGE_HOST_SHIM_H_
#define AUTOCHARGE_HOST_SHIM_H_

#include <stdint.h>

#include <deque>
#include <vector>

#include "Arduino.h"

namespace shim
{

struct Pin
{
  uint8_t mode = INPUT;
  uint8_t level = LOW;          // last digitalWrite (or analogWrite 0 / 255)
  int duty = 0;                 // last analogWrite argument (0 after a digitalWrite)
  bool output_seen = false;     // pinMode(OUTPUT) was called
  uint8_t level_at_output = LOW;  // the level when it first became an output
  uint64_t write_us = 0;        // [us] time of the last analogWrite
  unsigned writes = 0;          // analogWrite calls
};

struct AnalogWrite
{
  uint64_t t_us;  // [us]
  uint8_t pin;
  int val;
};

extern uint64_t now_us;                 // [us] simulated clock, set by the driver
extern Pin pins[NUM_PINS];
extern int adc[NUM_PINS];               // 10-bit analogRead() result per pin
extern std::deque<uint8_t> rx;          // bytes the sketch can Serial.read()
extern std::vector<uint8_t> tx;         // bytes the sketch wrote
extern std::vector<AnalogWrite> writes; // every analogWrite, in order
extern void (*isr[2])(void);            // attached interrupt handlers (INT0, INT1)
extern bool interrupts_on;
extern unsigned misuse;                 // calls the real core would not accept (bad pin, ...)
extern bool serial_begun;

// Runs an encoder edge's handler as the hardware would: not while interrupts are off.
bool fire(int interrupt);

}  // namespace shim

#endif

// The host Arduino stand-in's state (see Arduino.h, host_shim.h).
#include "host_shim.h"

namespace shim
{
uint64_t now_us = 0;
Pin pins[NUM_PINS];
int adc[NUM_PINS];
std::deque<uint8_t> rx;
std::vector<uint8_t> tx;
std::vector<AnalogWrite> writes;
void (*isr[2])(void) = {0, 0};
bool interrupts_on = true;
unsigned misuse = 0;
bool serial_begun = false;

bool fire(int interrupt)
{
  if (!interrupts_on || !isr[interrupt])
    return false;
  interrupts_on = false;  // an AVR ISR runs with interrupts off
  isr[interrupt]();
  interrupts_on = true;
  return true;
}
}  // namespace shim

using namespace shim;

static bool validPin(uint8_t pin)
{
  if (pin < NUM_PINS)
    return true;
  misuse++;
  return false;
}

unsigned long millis() { return (unsigned long)(now_us / 1000); }
unsigned long micros() { return (unsigned long)now_us; }

void pinMode(uint8_t pin, uint8_t mode)
{
  if (!validPin(pin))
    return;
  if (mode == OUTPUT && !pins[pin].output_seen)
  {
    pins[pin].output_seen = true;
    pins[pin].level_at_output = pins[pin].level;
  }
  pins[pin].mode = mode;
}

void digitalWrite(uint8_t pin, uint8_t val)
{
  if (!validPin(pin))
    return;
  pins[pin].level = val ? HIGH : LOW;
  pins[pin].duty = 0;  // as the core: a digitalWrite turns the pin's PWM off
}

int digitalRead(uint8_t pin) { return validPin(pin) ? pins[pin].level : LOW; }

void analogWrite(uint8_t pin, int val)
{
  if (!validPin(pin))
    return;
  writes.push_back(AnalogWrite{now_us, pin, val});
  pins[pin].duty = val;
  pins[pin].level = val >= 255 ? HIGH : LOW;
  pins[pin].write_us = now_us;
  pins[pin].writes++;
}

int analogRead(uint8_t pin)
{
  if (pin < A0)
    pin += A0;  // analogRead(0) means A0, as on the UNO
  return validPin(pin) ? adc[pin] : 0;
}

void analogReference(uint8_t) {}

void attachInterrupt(uint8_t interrupt, void (*handler)(void), int)
{
  if (interrupt < 2)
    isr[interrupt] = handler;
  else
    misuse++;
}

void noInterrupts() { interrupts_on = false; }
void interrupts() { interrupts_on = true; }

HardwareSerial Serial;

void HardwareSerial::begin(unsigned long) { serial_begun = true; }
int HardwareSerial::available() { return (int)rx.size(); }

int HardwareSerial::read()
{
  if (rx.empty())
    return -1;
  uint8_t b = rx.front();
  rx.pop_front();
  return b;
}

size_t HardwareSerial::write(uint8_t b)
{
  tx.push_back(b);
  return 1;
}

size_t HardwareSerial::write(const uint8_t *data, size_t n)
{
  tx.insert(tx.end(), data, data + n);
  return n;
}

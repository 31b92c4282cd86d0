// Host stand-in for the Arduino core (the subset the autocharge sketch and its rosserial client
// use), so the unchanged sketch builds with g++ and its sanitizers. Serial reads from and writes
// to byte buffers, millis()/micros() come from a simulated clock, the pin calls are recorded.
// The fuzz driver (fuzz_driver.cpp) reaches the recorded state through host_shim.h.
#ifndef AUTOCHARGE_HOST_ARDUINO_H_
#define AUTOCHARGE_HOST_ARDUINO_H_

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define HIGH 0x1
#define LOW 0x0
#define INPUT 0x0
#define OUTPUT 0x1
#define INPUT_PULLUP 0x2
#define CHANGE 1
#define FALLING 2
#define RISING 3
#define DEFAULT 1  // analogReference(): AVcc

// The UNO's analog pins as digital pin numbers (variants/standard/pins_arduino.h).
#define A0 14
#define A1 15
#define A2 16
#define A3 17
#define A4 18
#define A5 19
#define NUM_PINS 20

#define digitalPinToInterrupt(p) ((p) == 2 ? 0 : ((p) == 3 ? 1 : -1))

typedef bool boolean;
typedef uint8_t byte;

unsigned long millis();  // [ms] of the simulated clock
unsigned long micros();  // [us] of the simulated clock
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
int digitalRead(uint8_t pin);
void analogWrite(uint8_t pin, int val);
int analogRead(uint8_t pin);  // the 10-bit value the driver set for the pin
void analogReference(uint8_t mode);
void attachInterrupt(uint8_t interrupt, void (*isr)(void), int mode);
void noInterrupts();
void interrupts();

class HardwareSerial
{
public:
  void begin(unsigned long baud);
  int available();
  int read();  // -1 when nothing is waiting
  size_t write(uint8_t b);
  size_t write(const uint8_t *data, size_t n);
};

extern HardwareSerial Serial;

#endif

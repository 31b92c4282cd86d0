// ROS time (sec, nsec), as in rosserial_client's ros/time.h (the subset used here).
#ifndef AUTOCHARGE_ROS_TIME_H_
#define AUTOCHARGE_ROS_TIME_H_

#include <stdint.h>

namespace ros
{

inline void normalizeSecNSec(uint32_t &sec, uint32_t &nsec)
{
  sec += nsec / 1000000000UL;
  nsec %= 1000000000UL;
}

class Time
{
public:
  uint32_t sec;   // [s]
  uint32_t nsec;  // [ns]

  Time() : sec(0), nsec(0) {}
  Time(uint32_t s, uint32_t ns) : sec(s), nsec(ns) { normalizeSecNSec(sec, nsec); }

  double toSec() const { return (double)sec + 1e-9 * (double)nsec; }
  uint32_t toNsec() const { return sec * 1000000000UL + nsec; }  // wraps, like the original
  bool isZero() const { return sec == 0 && nsec == 0; }
};

}  // namespace ros

#endif

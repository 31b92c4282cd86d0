// Base class of every message, and the byte helpers the generated-style messages use.
// Only what the autocharge firmware needs; the API matches rosserial_client's ros/msg.h.
#ifndef AUTOCHARGE_ROS_MSG_H_
#define AUTOCHARGE_ROS_MSG_H_

#include <stdint.h>
#include <string.h>

namespace ros
{

class Msg
{
public:
  // Writes the ROS 1 serialization to outbuffer, returns the byte count.
  // The caller guarantees serializedLength() bytes of room.
  virtual int serialize(unsigned char *outbuffer) const = 0;
  // Reads the message from data, returns the byte count consumed.
  virtual int deserialize(unsigned char *data) = 0;
  // Byte count serialize() will write; lets the node handle check its buffer first
  // (not in the stock ros_lib, which serializes before checking).
  virtual uint16_t serializedLength() const = 0;
  virtual const char *getType() = 0;
  virtual const char *getMD5() = 0;

  static uint32_t floatBits(float f)
  {
    uint32_t b;
    memcpy(&b, &f, sizeof(b));
    return b;
  }
  static float bitsFloat(uint32_t b)
  {
    float f;
    memcpy(&f, &b, sizeof(f));
    return f;
  }

  static void put32(unsigned char *out, uint32_t v)
  {
    out[0] = (unsigned char)(v & 0xff);
    out[1] = (unsigned char)((v >> 8) & 0xff);
    out[2] = (unsigned char)((v >> 16) & 0xff);
    out[3] = (unsigned char)((v >> 24) & 0xff);
  }
  static uint32_t get32(const unsigned char *in)
  {
    return (uint32_t)in[0] | ((uint32_t)in[1] << 8) | ((uint32_t)in[2] << 16) |
           ((uint32_t)in[3] << 24);
  }

  // float64 on the wire from a float32 in memory (AVR's double is 32 bit): the exact IEEE754
  // double of f, as rosserial_arduino sends it, with inf/NaN and subnormals handled
  // (the stock avr64bit helper maps them wrongly). Little endian, 8 bytes.
  static int serializeAvrFloat64(unsigned char *outbuffer, const float f)
  {
    uint32_t b = floatBits(f);
    uint32_t sign = b & 0x80000000UL;
    int32_t exp = (int32_t)((b >> 23) & 0xff);
    uint32_t man = b & 0x7fffffUL;  // 23 bits
    uint32_t dexp;
    if (exp == 0xff)
    {
      dexp = 0x7ff;  // inf stays inf, NaN stays NaN (mantissa kept non-zero)
    }
    else if (exp == 0)
    {
      if (man == 0)
      {
        dexp = 0;  // +-0
      }
      else
      {
        // float subnormal: a normal double; shift the leading one out
        int32_t e = -126;
        while ((man & 0x800000UL) == 0)
        {
          man <<= 1;
          e--;
        }
        man &= 0x7fffffUL;
        dexp = (uint32_t)(e + 1023);
      }
    }
    else
    {
      dexp = (uint32_t)(exp - 127 + 1023);
    }
    // double: sign | 11 bit exponent | 52 bit mantissa = float mantissa << 29
    put32(outbuffer, (man & 0x7UL) << 29);
    put32(outbuffer + 4, sign | (dexp << 20) | (man >> 3));
    return 8;
  }

  // float64 from the wire into a float32, rounded to nearest; values beyond the float range
  // become +-inf (the caller rejects them), below it +-0.
  static int deserializeAvrFloat64(const unsigned char *inbuffer, float *f)
  {
    uint32_t lo = get32(inbuffer);
    uint32_t hi = get32(inbuffer + 4);
    uint32_t sign = hi & 0x80000000UL;
    int32_t dexp = (int32_t)((hi >> 20) & 0x7ff);
    uint32_t dman_hi = hi & 0xfffffUL;  // top 20 of 52 mantissa bits
    if (dexp == 0x7ff)
    {
      uint32_t nan = (dman_hi | lo) ? 0x400000UL : 0;
      *f = bitsFloat(sign | 0x7f800000UL | nan);
      return 8;
    }
    if (dexp == 0)
    {
      *f = bitsFloat(sign);  // zero or a double subnormal: far below float range
      return 8;
    }
    int32_t e = dexp - 1023;
    uint32_t man = (dman_hi << 3) | (lo >> 29);  // 23 bits
    if (lo & 0x10000000UL)  // round to nearest on the first dropped bit
    {
      man++;
      if (man & 0x800000UL)
      {
        man = 0;
        e++;
      }
    }
    if (e > 127)
    {
      *f = bitsFloat(sign | 0x7f800000UL);
    }
    else if (e >= -126)
    {
      *f = bitsFloat(sign | ((uint32_t)(e + 127) << 23) | man);
    }
    else
    {
      int32_t shift = -126 - e;  // into a float subnormal (truncated)
      uint32_t full = man | 0x800000UL;
      *f = bitsFloat(sign | (shift > 23 ? 0 : (full >> shift)));
    }
    return 8;
  }

  // ROS 1 string: uint32 length + bytes, no terminator.
  static int serializeString(unsigned char *out, const char *s)
  {
    uint32_t n = s ? (uint32_t)strlen(s) : 0;
    put32(out, n);
    if (n)
      memcpy(out + 4, s, n);
    return (int)(4 + n);
  }
  static uint16_t stringLength(const char *s)
  {
    return (uint16_t)(4 + (s ? strlen(s) : 0));
  }
};

}  // namespace ros

#endif

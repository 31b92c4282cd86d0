// Host check of the firmware library's float64 <-> float32 codec (lib/ros_lib/ros/msg.h).
// stdin, one per line: "e <float32 bits, hex>" to encode, "d <float64 bits, hex>" to decode.
// stdout: the resulting bits in hex, one line each. Driven by test/toolchain/test_firmware_build.py.
#include <cstdio>

#include "ros/msg.h"

int main()
{
  char op;
  unsigned long long v;
  unsigned char buf[8];
  while (std::scanf(" %c %llx", &op, &v) == 2)
  {
    if (op == 'e')
    {
      ros::Msg::serializeAvrFloat64(buf, ros::Msg::bitsFloat((uint32_t)v));
      unsigned long long out = 0;
      for (int i = 7; i >= 0; i--)
        out = (out << 8) | buf[i];
      std::printf("%016llx\n", out);
    }
    else
    {
      for (int i = 0; i < 8; i++)
        buf[i] = (unsigned char)((v >> (8 * i)) & 0xff);
      float f;
      ros::Msg::deserializeAvrFloat64(buf, &f);
      std::printf("%08lx\n", (unsigned long)ros::Msg::floatBits(f));
    }
  }
  return 0;
}

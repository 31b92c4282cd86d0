// std_msgs/Float32: one float32 (4 bytes little endian on the wire, as in memory).
#ifndef AUTOCHARGE_STD_MSGS_FLOAT32_H_
#define AUTOCHARGE_STD_MSGS_FLOAT32_H_

#include "ros/msg.h"

namespace std_msgs
{

class Float32 : public ros::Msg
{
public:
  typedef float _data_type;
  _data_type data;

  Float32() : data(0) {}

  virtual int serialize(unsigned char *outbuffer) const
  {
    put32(outbuffer, floatBits(data));
    return 4;
  }

  virtual int deserialize(unsigned char *inbuffer)
  {
    data = bitsFloat(get32(inbuffer));
    return 4;
  }

  virtual uint16_t serializedLength() const { return 4; }
  virtual const char *getType() { return "std_msgs/Float32"; }
  virtual const char *getMD5() { return "73fcbf46b49191e672908e50842a83d4"; }
};

}  // namespace std_msgs

#endif

// geometry_msgs/Vector3: three float64 on the wire, float in memory on AVR (32-bit double).
#ifndef AUTOCHARGE_GEOMETRY_MSGS_VECTOR3_H_
#define AUTOCHARGE_GEOMETRY_MSGS_VECTOR3_H_

#include "ros/msg.h"

namespace geometry_msgs
{

class Vector3 : public ros::Msg
{
public:
  typedef double _x_type;  // 32 bit on AVR, travels as the float64 of that float
  _x_type x;
  typedef double _y_type;
  _y_type y;
  typedef double _z_type;
  _z_type z;

  Vector3() : x(0), y(0), z(0) {}

  virtual int serialize(unsigned char *outbuffer) const
  {
    int offset = 0;
    offset += serializeAvrFloat64(outbuffer + offset, (float)x);
    offset += serializeAvrFloat64(outbuffer + offset, (float)y);
    offset += serializeAvrFloat64(outbuffer + offset, (float)z);
    return offset;
  }

  virtual int deserialize(unsigned char *inbuffer)
  {
    float v;
    int offset = 0;
    offset += deserializeAvrFloat64(inbuffer + offset, &v);
    x = v;
    offset += deserializeAvrFloat64(inbuffer + offset, &v);
    y = v;
    offset += deserializeAvrFloat64(inbuffer + offset, &v);
    z = v;
    return offset;
  }

  virtual uint16_t serializedLength() const { return 24; }
  virtual const char *getType() { return "geometry_msgs/Vector3"; }
  virtual const char *getMD5() { return "4a842b65f413084dc2b10fb484ea7f17"; }
};

}  // namespace geometry_msgs

#endif

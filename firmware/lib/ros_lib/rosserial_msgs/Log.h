// rosserial_msgs/Log: uint8 level + string msg, sent on topic 7 and logged by the host.
#ifndef AUTOCHARGE_ROSSERIAL_MSGS_LOG_H_
#define AUTOCHARGE_ROSSERIAL_MSGS_LOG_H_

#include "ros/msg.h"

namespace rosserial_msgs
{

class Log : public ros::Msg
{
public:
  uint8_t level;
  const char *msg;

  enum { ROSDEBUG = 0 };
  enum { INFO = 1 };
  enum { WARN = 2 };
  enum { ERROR = 3 };
  enum { FATAL = 4 };

  Log() : level(0), msg("") {}

  virtual int serialize(unsigned char *outbuffer) const
  {
    outbuffer[0] = level;
    return 1 + serializeString(outbuffer + 1, msg);
  }

  // The device never receives a Log.
  virtual int deserialize(unsigned char *) { return 0; }

  virtual uint16_t serializedLength() const { return (uint16_t)(1 + stringLength(msg)); }
  virtual const char *getType() { return "rosserial_msgs/Log"; }
  virtual const char *getMD5() { return "11abd731c25933261cd6183bd12d6295"; }
};

}  // namespace rosserial_msgs

#endif

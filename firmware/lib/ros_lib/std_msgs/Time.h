// std_msgs/Time: uint32 sec, uint32 nsec. Used for the time sync with the host (topic 10).
#ifndef AUTOCHARGE_STD_MSGS_TIME_H_
#define AUTOCHARGE_STD_MSGS_TIME_H_

#include "ros/msg.h"
#include "ros/time.h"

namespace std_msgs
{

class Time : public ros::Msg
{
public:
  ros::Time data;

  virtual int serialize(unsigned char *outbuffer) const
  {
    put32(outbuffer, data.sec);
    put32(outbuffer + 4, data.nsec);
    return 8;
  }

  virtual int deserialize(unsigned char *inbuffer)
  {
    data.sec = get32(inbuffer);
    data.nsec = get32(inbuffer + 4);
    return 8;
  }

  virtual uint16_t serializedLength() const { return 8; }
  virtual const char *getType() { return "std_msgs/Time"; }
  virtual const char *getMD5() { return "cd7166c74c552c311fbcc2fe5a7bc289"; }
};

}  // namespace std_msgs

#endif

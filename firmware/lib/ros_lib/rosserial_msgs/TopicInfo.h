// rosserial_msgs/TopicInfo: the device's answer to the host's topic request, and the
// reserved topic ids of rosserial protocol revision 1.
#ifndef AUTOCHARGE_ROSSERIAL_MSGS_TOPICINFO_H_
#define AUTOCHARGE_ROSSERIAL_MSGS_TOPICINFO_H_

#include "ros/msg.h"

namespace rosserial_msgs
{

class TopicInfo : public ros::Msg
{
public:
  uint16_t topic_id;
  const char *topic_name;
  const char *message_type;
  const char *md5sum;
  int32_t buffer_size;  // [bytes]

  enum { ID_PUBLISHER = 0 };
  enum { ID_SUBSCRIBER = 1 };
  enum { ID_SERVICE_SERVER = 2 };
  enum { ID_SERVICE_CLIENT = 4 };
  enum { ID_PARAMETER_REQUEST = 6 };
  enum { ID_LOG = 7 };
  enum { ID_TIME = 10 };
  enum { ID_TX_STOP = 11 };

  TopicInfo() : topic_id(0), topic_name(""), message_type(""), md5sum(""), buffer_size(0) {}

  virtual int serialize(unsigned char *outbuffer) const
  {
    int offset = 0;
    outbuffer[offset++] = (unsigned char)(topic_id & 0xff);
    outbuffer[offset++] = (unsigned char)(topic_id >> 8);
    offset += serializeString(outbuffer + offset, topic_name);
    offset += serializeString(outbuffer + offset, message_type);
    offset += serializeString(outbuffer + offset, md5sum);
    put32(outbuffer + offset, (uint32_t)buffer_size);
    return offset + 4;
  }

  // The device never receives a TopicInfo.
  virtual int deserialize(unsigned char *) { return 0; }

  virtual uint16_t serializedLength() const
  {
    return (uint16_t)(2 + stringLength(topic_name) + stringLength(message_type) +
                      stringLength(md5sum) + 4);
  }
  virtual const char *getType() { return "rosserial_msgs/TopicInfo"; }
  virtual const char *getMD5() { return "0ad51f88fc44892f8c10684077646005"; }
};

}  // namespace rosserial_msgs

#endif

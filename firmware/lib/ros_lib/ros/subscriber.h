// A subscriber: a topic name and a free function called with each message received on it.
#ifndef AUTOCHARGE_ROS_SUBSCRIBER_H_
#define AUTOCHARGE_ROS_SUBSCRIBER_H_

#include "rosserial_msgs/TopicInfo.h"

namespace ros
{

class Subscriber_
{
public:
  virtual void callback(unsigned char *data) = 0;
  virtual int getEndpointType() = 0;
  virtual const char *getMsgType() = 0;
  virtual const char *getMsgMD5() = 0;
  // Exact payload length a frame must have to be handed to callback() [bytes]
  // (fixed-size messages only; not in the stock ros_lib).
  virtual uint16_t getMsgLength() = 0;

  int id_;  // set by NodeHandle::subscribe()
  const char *topic_;
};

// ObjT exists for source compatibility only: member-function callbacks are not supported.
template <typename MsgT, typename ObjT = void>
class Subscriber : public Subscriber_
{
public:
  typedef void (*CallbackT)(const MsgT &);

  Subscriber(const char *topic_name, CallbackT cb,
             int endpoint = rosserial_msgs::TopicInfo::ID_SUBSCRIBER)
    : cb_(cb), endpoint_(endpoint)
  {
    topic_ = topic_name;
    id_ = 0;
  }

  virtual void callback(unsigned char *data)
  {
    msg.deserialize(data);
    cb_(msg);
  }
  virtual int getEndpointType() { return endpoint_; }
  virtual const char *getMsgType() { return msg.getType(); }
  virtual const char *getMsgMD5() { return msg.getMD5(); }
  virtual uint16_t getMsgLength() { return msg.serializedLength(); }

  MsgT msg;

private:
  CallbackT cb_;
  int endpoint_;
};

}  // namespace ros

#endif

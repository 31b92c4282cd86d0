// A publisher: a topic name and a message; its id is given by NodeHandle::advertise().
#ifndef AUTOCHARGE_ROS_PUBLISHER_H_
#define AUTOCHARGE_ROS_PUBLISHER_H_

#include "rosserial_msgs/TopicInfo.h"
#include "ros/node_handle_base.h"

namespace ros
{

class Publisher
{
public:
  Publisher(const char *topic_name, Msg *msg,
            int endpoint = rosserial_msgs::TopicInfo::ID_PUBLISHER)
    : topic_(topic_name), msg_(msg), id_(0), nh_(0), endpoint_(endpoint)
  {
  }

  // Frame bytes written, 0 while the link is down, -1 if it does not fit the buffer.
  int publish(const Msg *msg) { return nh_ ? nh_->publish(id_, msg) : 0; }
  int getEndpointType() { return endpoint_; }

  const char *topic_;
  Msg *msg_;
  int id_;  // set by NodeHandle::advertise()
  NodeHandleBase_ *nh_;

private:
  int endpoint_;
};

}  // namespace ros

#endif

// The part of the node handle publishers need, without its template parameters.
#ifndef AUTOCHARGE_ROS_NODE_HANDLE_BASE_H_
#define AUTOCHARGE_ROS_NODE_HANDLE_BASE_H_

#include "ros/msg.h"

namespace ros
{

class NodeHandleBase_
{
public:
  virtual int publish(int id, const Msg *msg) = 0;
  virtual int spinOnce() = 0;
  virtual bool connected() = 0;
};

}  // namespace ros

#endif

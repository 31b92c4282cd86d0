// Entry point of the autocharge rosserial client library (a small stand-in for ros_lib).
#ifndef AUTOCHARGE_ROS_H_
#define AUTOCHARGE_ROS_H_

#include "ArduinoHardware.h"
#include "ros/node_handle.h"

namespace ros
{
// 2 subscribers, 2 publishers, 128-byte input and output buffers: about half the UNO's RAM
// less than the stock 25/25/280/280 node handle.
typedef NodeHandle_<ArduinoHardware, 2, 2, 128, 128> NodeHandle;
}  // namespace ros

#endif

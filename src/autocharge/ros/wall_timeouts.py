"""Counting wall-clock waits that expired, so a simulated run that depended on machine load
says so.

A node in the lockstep simulation waits in wall time in a few places (the bridge for the
pipeline's answer to a frame, the pipeline for tf at a frame's stamp). A wait that runs out
means the run went on without what it waited for, and its result may differ on a loaded
machine. Each such node counts them and publishes its count, latched, on ``wall_timeouts``
(diagnostic_msgs/KeyValue: key = node name, value = the count as text) at start and on every
change; dock_monitor adds them up into the run's result.
"""
import time

import rospy
from diagnostic_msgs.msg import KeyValue
from autocharge.ros.publishers import Publisher

TOPIC = "wall_timeouts"
TF_POLL = 0.0005  # [s] wall clock between tf checks while waiting


class WallTimeouts:
    """``expired(what)`` counts one expired wait (and warns, throttled)."""

    def __init__(self):
        self.count = 0
        self._pub = Publisher(TOPIC, KeyValue, queue_size=1, latch=True)
        self._pub.publish(KeyValue(key=rospy.get_name(), value="0"))

    def expired(self, what):
        self.count += 1
        self._pub.publish(KeyValue(key=rospy.get_name(), value=str(self.count)))
        rospy.logwarn_throttle(5.0, "%s: wall-clock wait expired (%d so far): %s"
                               % (rospy.get_name(), self.count, what))


def lookup_transform(buffer, target, source, stamp, timeout, counter):
    """tf2 transform ``target <- source`` at ``stamp``, waiting up to ``timeout`` [s] of wall
    clock (tf2's own timeout sleeps in ROS time, which stands still while a lockstep simulation
    holds its clock). An expired wait is counted on ``counter`` (a WallTimeouts); then tf2's
    lookup raises as usual."""
    deadline = time.monotonic() + timeout
    while not buffer.can_transform(target, source, stamp):
        if time.monotonic() >= deadline:
            counter.expired("no tf %s -> %s at t=%.3f s within %.2f s"
                            % (source, target, stamp.to_sec(), timeout))
            break
        time.sleep(TF_POLL)
    return buffer.lookup_transform(target, source, stamp).transform

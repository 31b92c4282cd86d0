"""Publishers of the package's nodes: safe to call while the node shuts down, and the
synchronous kind for the lockstep simulation's critical path."""
import warnings

import rospy
from tf2_msgs.msg import TFMessage


class Publisher(rospy.Publisher):
    """rospy.Publisher whose publish() after the node's shutdown has begun is dropped: a
    callback still running when rospy closes the topics (as every node's does when a launch
    ends) would otherwise end in a ROSException that rospy logs as an ERROR "bad callback"."""

    def publish(self, *args, **kwargs):
        try:
            super().publish(*args, **kwargs)
        except rospy.ROSException:
            # requested, not is_shutdown(): rospy closes the topics before it raises that flag
            if not rospy.core.is_shutdown_requested():
                raise
            rospy.logdebug("%s: not published, the node is shutting down", self.resolved_name)


def sync_publisher(topic, msg_class, **kwargs):
    """A publisher that writes in the caller's thread (no queue_size). rospy's queued publisher
    hands each message to a writer thread per subscriber and yields to it: about 0.4 ms a
    message to four subscribers, against 0.02-0.04 ms written directly. It also keeps the order
    of the caller's messages. For local subscribers: a slow one holds up the caller."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy warns when queue_size is left out
        return Publisher(topic, msg_class, **kwargs)


class TransformBroadcaster:
    """tf2_ros.TransformBroadcaster on a Publisher: ``sendTransform(t)`` with one
    TransformStamped or a list publishes them on /tf, and after shutdown has begun drops them
    as Publisher does."""

    def __init__(self):
        self.pub = Publisher("/tf", TFMessage, queue_size=100)

    def sendTransform(self, transform):  # noqa: N802 (tf2_ros's name)
        self.pub.publish(TFMessage(transform if isinstance(transform, list) else [transform]))

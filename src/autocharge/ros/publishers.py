"""Publishers for the lockstep simulation's critical path."""
import warnings

import rospy


def sync_publisher(topic, msg_class, **kwargs):
    """A publisher that writes in the caller's thread (no queue_size). rospy's queued publisher
    hands each message to a writer thread per subscriber and yields to it: about 0.4 ms a
    message to four subscribers, against 0.02-0.04 ms written directly. It also keeps the order
    of the caller's messages. For local subscribers: a slow one holds up the caller."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy warns when queue_size is left out
        return rospy.Publisher(topic, msg_class, **kwargs)

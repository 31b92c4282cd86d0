"""Fault injection for the simulated docking's rostests (test_faults.py), run in the test node.

``CameraRelay`` sits between the bridge's camera (camera/image_raw, camera/camera_info) and the
detector (camera/image_test, camera/info_test) and, on request, from the next frame on: drops
every frame for a span of sim time (a stalled camera), replaces frames by images of the wrong
size or encoding, replaces camera_info by one with zeros in K, or shifts the stamps back.
``ClockRelay`` sits between the bridge's sim time (/clock_bridge) and every other node's
(/clock) and, on request, sets it back by a span and keeps it there (a replayed bag restarted;
CameraRelay shifts the frames' stamps alike). Each records the stamps [s] of the frames it
tampered with, by the bridge's time.
"""
import threading

import rospy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image

from autocharge.ros.publishers import Publisher

BIG_BUFFER = 2 ** 24  # [bytes] rospy's receive buffer for whole images
BAD_SIZE = (320, 240)  # [px] width, height of the wrong-size images
BAD_ENCODING = "yuv422"  # an encoding the detector does not handle


def _shifted(stamp, offset):
    """``stamp`` (rospy.Time) moved by ``offset`` [s]."""
    return stamp + rospy.Duration.from_sec(offset)


class CameraRelay:
    def __init__(self):
        self.lock = threading.Lock()
        self.stall_for = None     # [s] requested stall, from the next frame on
        self.stall = None         # (start, end) [s] stamps dropped
        self.bad_images = 0       # frames still to spoil (alternately wrong size, encoding)
        self.bad_infos = 0        # camera_infos still to spoil
        self.offset = 0.0         # [s] added to every stamp
        self.dropped, self.spoiled, self.spoiled_infos = [], [], []
        self.image_pub = Publisher("camera/image_test", Image, queue_size=1, tcp_nodelay=True)
        self.info_pub = Publisher("camera/info_test", CameraInfo, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("camera/camera_info", CameraInfo, self.on_info, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber("camera/image_raw", Image, self.on_image, queue_size=1,
                         buff_size=BIG_BUFFER, tcp_nodelay=True)

    def _stalled(self, t):
        """True when the frame stamped t [s] (bridge time) falls in the stall (lock held)."""
        if self.stall_for is not None:
            self.stall, self.stall_for = (t, t + self.stall_for - 1e-6), None
        return self.stall is not None and self.stall[0] <= t < self.stall[1]

    def on_info(self, msg):
        t = msg.header.stamp.to_sec()
        with self.lock:
            if self._stalled(t):
                return
            if self.bad_infos > 0:
                self.bad_infos -= 1
                self.spoiled_infos.append(t)
                msg.K = [0.0] * 9
                msg.P = [0.0] * 12
            msg.header.stamp = _shifted(msg.header.stamp, self.offset)
        self.info_pub.publish(msg)

    def on_image(self, msg):
        t = msg.header.stamp.to_sec()
        with self.lock:
            if self._stalled(t):
                self.dropped.append(t)
                return
            if self.bad_images > 0:
                self.bad_images -= 1
                self.spoiled.append(t)
                if self.bad_images % 2:
                    msg.width, msg.height = BAD_SIZE
                    msg.step = 3 * msg.width
                    msg.data = b"\x80" * (msg.step * msg.height)
                else:
                    msg.encoding = BAD_ENCODING
            msg.header.stamp = _shifted(msg.header.stamp, self.offset)
        self.image_pub.publish(msg)

    def stall_camera(self, seconds):
        """Drop every frame (image and camera_info) for ``seconds`` [s] of sim time."""
        with self.lock:
            self.stall_for = seconds

    def spoil_images(self, count):
        with self.lock:
            self.bad_images = count

    def spoil_infos(self, count):
        with self.lock:
            self.bad_infos = count

    def shift(self, offset):
        with self.lock:
            self.offset = offset


class ClockRelay:
    """/clock_bridge -> /clock, plus ``offset`` [s]."""

    def __init__(self):
        self.offset = 0.0
        self.jumped_at = None  # [s] bridge time of the first clock set back
        self.latest = None     # [s] bridge time of the latest clock
        self.pub = Publisher("/clock", Clock, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("/clock_bridge", Clock, self.on_clock, queue_size=10, tcp_nodelay=True)

    def on_clock(self, msg):
        self.latest = msg.clock.to_sec()
        offset = self.offset
        if offset and self.jumped_at is None:
            self.jumped_at = msg.clock.to_sec()
        self.pub.publish(Clock(clock=_shifted(msg.clock, offset)))

    def jump(self, offset):
        self.offset = offset

    def bridge_time(self):
        """[s] the bridge's latest sim time (the relay's input, without the offset)."""
        return self.latest

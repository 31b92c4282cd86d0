"""docking node: distance_angle -> cmd_vel, the two-phase algorithm (thesis 3.2, 4.2.2).

Publishes one ``cmd_vel`` (geometry_msgs/Twist) and one ``docking_state``
(autocharge/DockingState) per camera frame: for a frame with the tag, the answer to its
``distance_angle``; for a frame without it (an ``ar_pose_marker`` message that lacks
``~marker_id``), the last command again until ``~tag_timeout``, then a zero Twist. So every
frame is answered (the simulation's lockstep relies on that), and the robot stops when the tag
is lost, when docked, and on shutdown. A timer stops it too if no frames come at all.
"""
import math
import threading
from dataclasses import dataclass

import rospy
from geometry_msgs.msg import Twist

from autocharge.docking import DockingConfig, DockingController
from autocharge.config import check
from autocharge.msg import AlvarMarkers, DistanceAngle, DockingState
from autocharge.ros import params

WATCHDOG_RATE = 10.0  # [Hz] how often the tag timeout is checked


@dataclass
class NodeConfig:
    marker_id: int = 0  # [-] the station's tag: frames without it are answered by holding

    def __post_init__(self):
        self.marker_id = int(check("marker_id", self.marker_id, 0))


class DockingNode:
    def __init__(self):
        self.cfg = params.load(NodeConfig)
        self.controller = DockingController(params.load(DockingConfig))
        self.last_cmd = None
        self.lock = threading.Lock()  # the three callbacks run in different threads
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.state_pub = rospy.Publisher("docking_state", DockingState, queue_size=10)
        self.phase = None
        rospy.on_shutdown(self.stop)
        self.sub = rospy.Subscriber("distance_angle", DistanceAngle, self.on_input, queue_size=1)
        self.frames = rospy.Subscriber("ar_pose_marker", AlvarMarkers, self.on_frame, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(1.0 / WATCHDOG_RATE), self.on_timer)

    def on_input(self, msg):
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        with self.lock:
            try:
                cmd = self.controller.update(msg.distance, msg.angle, msg.orientation, t)
            except ValueError as e:
                rospy.logwarn_throttle(2.0, "docking: input ignored: %s" % e)
                return
            self.publish(cmd, msg)

    def on_frame(self, msg):
        """A camera frame without the tag: hold the last command until the tag timeout."""
        if any(m.id == self.cfg.marker_id for m in msg.markers):
            return  # answered through distance_angle
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        with self.lock:
            cmd = self.controller.check_timeout(t) or self.last_cmd
            if cmd is not None:
                self.publish(cmd, None, msg.header.stamp)

    def on_timer(self, _event):
        # The stop goes out once, on entering waiting / tag_lost: the robot's own command
        # timeouts keep it stopped, and a simulation in lockstep must not take a timer's
        # message for the answer to a camera frame.
        with self.lock:
            cmd = self.controller.check_timeout(rospy.get_time())
            if cmd is not None and cmd.phase != self.phase:
                self.publish(cmd, None)

    def publish(self, cmd, msg, stamp=None):
        self.last_cmd = cmd
        twist = Twist()
        twist.linear.x, twist.angular.z = cmd.linear, cmd.angular
        self.cmd_pub.publish(twist)
        state = DockingState(phase=cmd.phase, linear=cmd.linear, angular=cmd.angular,
                             desired_orientation=cmd.desired_orientation)
        if msg is not None:
            state.header = msg.header
            state.distance, state.angle, state.orientation = msg.distance, msg.angle, msg.orientation
        else:
            state.header.stamp = stamp if stamp is not None else rospy.Time.now()
            state.distance = state.angle = state.orientation = float("nan")
        self.state_pub.publish(state)
        if cmd.phase != self.phase:
            rospy.loginfo("docking: %s -> %s (distance %.3f m, angle %.1f deg, orientation %.1f deg)",
                          self.phase, cmd.phase, state.distance, math.degrees(state.angle),
                          math.degrees(state.orientation))
            self.phase = cmd.phase
        rospy.logdebug("docking %s: v %.3f m/s w %.3f rad/s", cmd.phase, cmd.linear, cmd.angular)

    def stop(self):
        """Safe state: zero velocity (called on shutdown)."""
        self.cmd_pub.publish(Twist())

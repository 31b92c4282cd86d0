"""docking node: distance_angle -> cmd_vel, the two-phase algorithm (thesis 3.2, 4.2.2).

Publishes one ``cmd_vel`` (geometry_msgs/Twist) and one ``docking_state``
(autocharge/DockingState) per ``distance_angle`` input, and a zero Twist when the tag has not
been seen for ``~tag_timeout``, when docked, and on shutdown.
"""
import math

import rospy
from geometry_msgs.msg import Twist

from autocharge.docking import DockingConfig, DockingController
from autocharge.msg import DistanceAngle, DockingState
from autocharge.ros import params

WATCHDOG_RATE = 10.0  # [Hz] how often the tag timeout is checked


class DockingNode:
    def __init__(self):
        self.controller = DockingController(params.load(DockingConfig))
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.state_pub = rospy.Publisher("docking_state", DockingState, queue_size=10)
        self.phase = None
        rospy.on_shutdown(self.stop)
        self.sub = rospy.Subscriber("distance_angle", DistanceAngle, self.on_input, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration(1.0 / WATCHDOG_RATE), self.on_timer)

    def on_input(self, msg):
        t = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time()
        try:
            cmd = self.controller.update(msg.distance, msg.angle, msg.orientation, t)
        except ValueError as e:
            rospy.logwarn_throttle(2.0, "docking: input ignored: %s" % e)
            return
        self.publish(cmd, msg)

    def on_timer(self, _event):
        cmd = self.controller.check_timeout(rospy.get_time())
        if cmd is not None:
            self.publish(cmd, None)

    def publish(self, cmd, msg):
        twist = Twist()
        twist.linear.x, twist.angular.z = cmd.linear, cmd.angular
        self.cmd_pub.publish(twist)
        state = DockingState(phase=cmd.phase, linear=cmd.linear, angular=cmd.angular,
                             desired_orientation=cmd.desired_orientation)
        if msg is not None:
            state.header = msg.header
            state.distance, state.angle, state.orientation = msg.distance, msg.angle, msg.orientation
        else:
            state.header.stamp = rospy.Time.now()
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

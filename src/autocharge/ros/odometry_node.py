"""ROS node around autocharge.base.odometry: wheel_encoder ticks -> odom, tf, wheel_speeds.

Subscribes ``wheel_encoder`` (geometry_msgs/Vector3: x left, y right ticks the firmware counted
in the ``tick_period`` before the message; no header, so the arrival time rospy.Time.now() is
the message's time).
Publishes ``odom`` (nav_msgs/Odometry), tf ``odom_frame -> base_frame`` (optional) and
``wheel_speeds`` (geometry_msgs/Vector3Stamped: x left, y right wheel speed [rad/s], z 0).
"""
import dataclasses

import rospy
from geometry_msgs.msg import TransformStamped, Vector3, Vector3Stamped
from nav_msgs.msg import Odometry as OdometryMsg

from autocharge import geometry
from autocharge.config import ConfigError
from autocharge.base.odometry import (SPEED_FIRST, SPEED_GAP, SPEED_OK, Odometry, OdometryConfig,
                                 OdometryInputError)
from autocharge.ros import params
from autocharge.ros.conversions import matrix_to_pose, matrix_to_transform
from autocharge.ros.publishers import Publisher, TransformBroadcaster

# Variance reported for what wheel odometry does not measure (z, roll, pitch, lateral speed)
# and for a twist it could not compute (first message, gap): "unknown" to a fusing filter.
UNKNOWN_VARIANCE = 1e6


@dataclasses.dataclass
class OdometryNodeConfig(OdometryConfig):
    # The firmware's wheel_encoder period (firmware/README.md), not the jittery arrival interval.
    tick_period: float = 0.1
    odom_frame: str = "odom"
    base_frame: str = "base_footprint"  # REP 120: the URDF's root, base_link on the floor
    publish_tf: bool = True

    def __post_init__(self):
        OdometryConfig.__post_init__(self)
        for name in ("odom_frame", "base_frame"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value.strip("/"):
                raise ConfigError("parameter %s=%r must be a frame name" % (name, value))
            setattr(self, name, value.lstrip("/"))  # tf2 frame ids carry no leading slash
        if not isinstance(self.publish_tf, bool):
            raise ConfigError("parameter publish_tf=%r must be true or false" % (self.publish_tf,))


def _covariance6(diag3, block3=None):
    """Row-major 6x6 covariance over (x, y, z, roll, pitch, yaw) as a 36-list; the 3x3
    ``block3`` over (x, y, yaw) goes into its places, ``diag3`` fills the (z, roll, pitch)."""
    cov = [0.0] * 36
    for i, var in zip((2, 3, 4), diag3):
        cov[i * 6 + i] = var
    if block3 is not None:
        idx = (0, 1, 5)
        for a in range(3):
            for b in range(3):
                cov[idx[a] * 6 + idx[b]] = float(block3[a][b])
    return cov


class OdometryNode:
    def __init__(self):
        self.config = params.load(OdometryNodeConfig,
                                  defaults=params.wheel_defaults(params.robot_model()))
        self.odometry = Odometry(self.config)
        self.odom_pub = Publisher("odom", OdometryMsg, queue_size=10)
        self.speed_pub = Publisher("wheel_speeds", Vector3Stamped, queue_size=10)
        self.tf_broadcaster = TransformBroadcaster() if self.config.publish_tf else None
        self.sub = rospy.Subscriber("wheel_encoder", Vector3, self.on_ticks, queue_size=20)
        rospy.loginfo("odometry: %s -> %s, waiting for wheel_encoder", self.config.odom_frame,
                      self.config.base_frame)

    def on_ticks(self, msg):
        stamp = rospy.Time.now()
        try:
            state = self.odometry.update(msg.x, msg.y, stamp.to_sec())
        except (OdometryInputError, ValueError) as e:
            rospy.logwarn_throttle(5.0, "odometry: rejected wheel_encoder message: %s" % e)
            return
        if state.speed_status == SPEED_FIRST:
            rospy.loginfo("odometry: first wheel_encoder message")
        elif state.speed_status == SPEED_GAP:
            rospy.logwarn_throttle(5.0, "odometry: %.2f s since the previous wheel_encoder "
                                   "message (max_interval %.2f s): no speed from this one"
                                   % (state.interval, self.config.max_interval))
        elif state.speed_status != SPEED_OK:
            rospy.logwarn_throttle(5.0, "odometry: wheel_encoder arrival time went back "
                                   "(%s s): no speed from this message" % state.interval)
        self.publish(state, stamp)

    def publish(self, state, stamp):
        c = self.config
        pose_tf = geometry.planar_transform(state.x, state.y, state.yaw)
        msg = OdometryMsg()
        msg.header.stamp = stamp
        msg.header.frame_id = c.odom_frame
        msg.child_frame_id = c.base_frame
        msg.pose.pose = matrix_to_pose(pose_tf)
        msg.pose.covariance = _covariance6((UNKNOWN_VARIANCE,) * 3, state.pose_covariance)
        if state.speed_status == SPEED_OK:
            msg.twist.twist.linear.x = state.v
            msg.twist.twist.angular.z = state.w
            # twist covariance over (vx, vy, vz, wx, wy, wz): vy is 0 by the wheels'
            # constraint but not measured, so it is reported unknown like the rest.
            block = [[state.v_variance, 0.0, 0.0], [0.0, UNKNOWN_VARIANCE, 0.0],
                     [0.0, 0.0, state.w_variance]]
            msg.twist.covariance = _covariance6((UNKNOWN_VARIANCE,) * 3, block)
            speeds = Vector3Stamped()
            speeds.header.stamp = stamp
            speeds.header.frame_id = c.base_frame
            speeds.vector.x, speeds.vector.y = state.wl, state.wr
            self.speed_pub.publish(speeds)
            rospy.logdebug("odom: left [%.3f] right [%.3f] rad/s, v %.3f m/s w %.3f rad/s, "
                           "dt %.3f s", state.wl, state.wr, state.v, state.w, state.interval)
        else:
            msg.twist.covariance = _covariance6((UNKNOWN_VARIANCE,) * 3,
                                                [[UNKNOWN_VARIANCE if a == b else 0.0
                                                  for b in range(3)] for a in range(3)])
        self.odom_pub.publish(msg)
        if self.tf_broadcaster is not None:
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = c.odom_frame
            t.child_frame_id = c.base_frame
            t.transform = matrix_to_transform(pose_tf)
            self.tf_broadcaster.sendTransform(t)

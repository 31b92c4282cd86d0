"""The pybullet bridge's state topics (autocharge.ros.bridge_node): the world's state at a sim
time as odom's tf, odom, ground_truth/odom, joint_states and ground_truth/contact, and the
static transforms. Lockstep can hold a time's messages back until the pipeline has answered
a frame (``hold``, ``send_held``)."""
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from tf2_msgs.msg import TFMessage

from autocharge import geometry, kinematics
from autocharge.ros.conversions import matrix_to_pose, matrix_to_transform, sec_to_stamp
from autocharge.ros.publishers import sync_publisher

# Odometry covariance, as gazebo_ros_diff_drive fills it: (x, y, z, roll, pitch, yaw) diagonal
# [m^2, rad^2]; z, roll and pitch are not observed by a planar robot (huge variance).
ODOM_COVARIANCE_DIAGONAL = (1e-5, 1e-5, 1e12, 1e12, 1e12, 1e-3)


def _covariance():
    c = [0.0] * 36
    for i, v in enumerate(ODOM_COVARIANCE_DIAGONAL):
        c[7 * i] = v
    return c


class StateTopics:
    """The state topics of a World ``world`` under BridgeConfig ``cfg``; ``publish(t)`` once
    per state update (a stamp goes out once)."""

    def __init__(self, cfg, world):
        self.cfg, self.world = cfg, world
        self.odom_pub = sync_publisher("odom", Odometry)
        self.joint_pub = sync_publisher("joint_states", JointState)
        self.truth_pub = sync_publisher("ground_truth/odom", Odometry)
        # latched, on change only: a Bool per state update cost a write per subscriber
        self.contact_pub = rospy.Publisher("ground_truth/contact", Bool, queue_size=1, latch=True)
        self.tf_pub = sync_publisher("/tf", TFMessage)  # what tf2_ros's broadcaster does
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self._last_stamp = None             # [s] sim time the state topics last went out
        self._contact = False
        self._contact_sent = False
        self._covariance = _covariance()
        self._held = []                     # state messages held back until an answer came

    def publish_static(self):
        """tf_static: world -> each station, world -> odom."""
        cfg = self.cfg
        odom = (np.eye(4) if cfg.odometry_source == "world"
                else geometry.planar_transform(cfg.start_x, cfg.start_y, cfg.start_yaw))
        self.tf_static.sendTransform(
            [self._tf(0.0, cfg.world_frame, d.frame, d.T_world_station())
             for d in self.world.docks.values()]
            + [self._tf(0.0, cfg.world_frame, cfg.odometry_frame, odom)])

    def publish(self, t, truth=True):
        for pub, msg in self.messages(t, truth):
            pub.publish(msg)

    def hold(self, t):
        """Lockstep: the state of sim time t [s] held back until the answer to a frame is in."""
        self._held += self.messages(t)

    def resend(self):
        """The next publish goes out even at the last stamp (a tf listener came late)."""
        self._last_stamp = None

    def send_held(self):
        """Publish the state held back while the pipeline answered a frame (lockstep)."""
        held, self._held = self._held, []
        for pub, msg in held:
            pub.publish(msg)

    def messages(self, t, truth=True):
        """[(publisher, message)] of the world's state at sim time t [s]: odom's tf, odom,
        ground truth, joint_states, contact (on change). Lockstep holds back those of the
        times between a frame and its answer: a pipeline that looks up the odometry at the
        frame's stamp must find it as the newest, not between two others, where tf2
        interpolates (its slerp at fraction 0 differs from the sample in the last bits, and
        which case a lookup meets would depend on the machine's load)."""
        if self._last_stamp == t:  # once per stamp: tf2 rejects repeated stamps
            return []
        self._last_stamp = t
        out = []
        cfg, world = self.cfg, self.world
        stamp = sec_to_stamp(t)
        (ql, qr), (wl, wr) = world.wheel_states()
        pose = world.base_pose()
        lin, ang = world.base_twist()
        if cfg.odometry_source == "external":
            odom_pose = None
        elif cfg.odometry_source == "encoder":
            o = world.odometry
            odom_pose = geometry.transform((o.x, o.y, world.radius),
                                           geometry.quaternion_from_yaw(o.yaw))
            v, w = kinematics.body_twist(wl, wr, cfg.wheel_separation, world.radius)
            odom_lin, odom_ang = (v, 0.0, 0.0), (0.0, 0.0, w)
        else:
            odom_pose, odom_lin, odom_ang = pose, lin, ang
        # odom's child below base_link (the twist is base_link's: the same axes, and the
        # footprint's origin only differs by the roll and pitch rates times the axle height)
        if odom_pose is not None:
            odom_pose = odom_pose @ world.frame_in_base(cfg.robot_base_frame)
            out.append((self.tf_pub, TFMessage([self._tf(t, cfg.odometry_frame,
                                                          cfg.robot_base_frame, odom_pose)])))
            # a message nobody subscribes to is not built (in a headless run nobody reads odom:
            # the pipeline takes the odometry from tf)
            if self.odom_pub.get_num_connections():
                out.append((self.odom_pub, self._odometry(
                    stamp, cfg.odometry_frame, cfg.robot_base_frame, odom_pose, odom_lin, odom_ang,
                    self._covariance)))
        if truth and self.truth_pub.get_num_connections():
            out.append((self.truth_pub, self._odometry(stamp, cfg.world_frame, "base_link", pose,
                                                       lin, ang, [0.0] * 36)))
        if self.joint_pub.get_num_connections():
            js = JointState(name=["left_wheel_joint", "right_wheel_joint"], position=[ql, qr],
                            velocity=[wl, wr])
            js.header.stamp = stamp
            out.append((self.joint_pub, js))
        contact = world.in_contact()
        if contact != self._contact or not self._contact_sent:
            if contact != self._contact:
                rospy.loginfo("pybullet_bridge: robot %s the station at t=%.3f s",
                              "touches" if contact else "no longer touches", t)
            self._contact, self._contact_sent = contact, True
            out.append((self.contact_pub, Bool(data=contact)))
        return out

    @staticmethod
    def _odometry(stamp, frame, child, pose, lin, ang, covariance):
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = frame
        msg.child_frame_id = child
        msg.pose.pose = matrix_to_pose(pose)
        msg.pose.covariance = covariance
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = lin
        msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = ang
        msg.twist.covariance = covariance
        return msg

    @staticmethod
    def _tf(t, parent, child, matrix):
        msg = TransformStamped()
        msg.header.stamp = sec_to_stamp(t)
        msg.header.frame_id = parent
        msg.child_frame_id = child
        msg.transform = matrix_to_transform(matrix)
        return msg

"""A camera frame's tags and the robot's odometry pose, from tf at the frame's stamp: what the
distance_angle and docking nodes measure the station from (thesis 4.2.1).

tf is waited for in wall clock (``autocharge.ros.wall_timeouts``: a lockstep simulation holds
its clock while it waits for the pipeline), each expired wait counted on ``wall_timeouts``.
"""
import rospy
import tf2_ros

from autocharge.docking.dock import TagObservation
from autocharge.geometry import Pose2D, yaw_from_quaternion
from autocharge.ros.conversions import pose_to_matrix, transform_to_matrix
from autocharge.ros.wall_timeouts import WallTimeouts, lookup_transform

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)


def marker_stamp(marker, msg):
    """The stamp of an AlvarMarker (its own, else its AlvarMarkers message's)."""
    return marker.header.stamp if not marker.header.stamp.is_zero() else msg.header.stamp


class FrameReader:
    """tf lookups for camera frames: ``camera_frame`` is the camera's body frame (x forward,
    y left), ``odom_frame`` -> ``base_frame`` the odometry, ``tf_timeout`` [s] of wall clock."""

    def __init__(self, camera_frame, odom_frame, base_frame, tf_timeout):
        self.camera_frame, self.odom_frame, self.base_frame = camera_frame, odom_frame, base_frame
        self.tf_timeout = tf_timeout
        self.tf_buffer = tf2_ros.Buffer(rospy.Duration(10.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer, tcp_nodelay=True)
        self.timeouts = WallTimeouts()

    def lookup(self, target, source, stamp):
        """tf ``target <- source`` at ``stamp`` (rospy.Time; Time(0) = the latest); raises one
        of TF_ERRORS when there is none within tf_timeout."""
        return lookup_transform(self.tf_buffer, target, source, stamp, self.tf_timeout, self.timeouts)

    def tag_in_camera(self, marker, msg):
        """4x4 pose of an AlvarMarker's tag in camera_frame at its stamp (raises TF_ERRORS)."""
        frame = marker.pose.header.frame_id or msg.header.frame_id
        return transform_to_matrix(self.lookup(self.camera_frame, frame, marker_stamp(marker, msg))) \
            @ pose_to_matrix(marker.pose.pose)

    def odom_yaw(self, stamp):
        """[rad] yaw of base_frame in odom_frame at ``stamp`` (raises TF_ERRORS)."""
        q = self.lookup(self.odom_frame, self.base_frame, stamp).rotation
        return yaw_from_quaternion((q.x, q.y, q.z, q.w))

    def odom_pose(self, stamp):
        """Pose2D of base_frame in odom_frame at ``stamp``, or None (warned, throttled)."""
        try:
            tf = self.lookup(self.odom_frame, self.base_frame, stamp)
        except TF_ERRORS as e:
            rospy.logwarn_throttle(2.0, "%s: no odometry pose at t=%.3f s: %s"
                                   % (rospy.get_name(), stamp.to_sec(), e))
            return None
        q = tf.rotation
        return Pose2D(tf.translation.x, tf.translation.y, yaw_from_quaternion((q.x, q.y, q.z, q.w)))

    def tags(self, msg):
        """(dict tag id -> TagObservation, number of tags left out for want of tf (warned,
        throttled)) of an AlvarMarkers message."""
        out, missing = {}, 0
        for marker in msg.markers:
            try:
                out[marker.id] = TagObservation(self.tag_in_camera(marker, msg), marker.confidence == 0)
            except TF_ERRORS as e:
                missing += 1
                rospy.logwarn_throttle(2.0, "%s: tag %d: no transform at the marker's stamp: %s"
                                       % (rospy.get_name(), marker.id, e))
        return out, missing

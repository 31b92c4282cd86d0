"""distance_angle node: ar_pose_marker + tf -> distance_angle (thesis 4.2.1).

Subscribes ``ar_pose_marker`` (autocharge/AlvarMarkers), looks up the tag pose in
``~camera_frame`` and the robot yaw (``~odom_frame`` -> ``~base_frame``) in tf at the marker's
stamp, and publishes ``distance_angle`` (autocharge/DistanceAngle) with the same stamp.
"""
import math
from dataclasses import dataclass

import rospy

from autocharge.config import check
from autocharge.docking.measurement import DistanceAngleExtractor, ExtractionConfig, InvalidPose
from autocharge.msg import AlvarMarkers, DistanceAngle
from autocharge.ros import params
from autocharge.ros.tag_frames import TF_ERRORS, FrameReader, marker_stamp
from autocharge.ros.publishers import Publisher


@dataclass
class NodeConfig:
    marker_id: int = 0              # [-] id of the station's tag
    camera_frame: str = "camera_link"  # body frame of the camera (x forward, y left, z up)
    odom_frame: str = "odom"
    base_frame: str = "base_link"
    tf_timeout: float = 0.2         # [s] wall clock to wait for tf at the marker's stamp

    def __post_init__(self):
        self.marker_id = int(check("marker_id", self.marker_id, 0))
        self.tf_timeout = check("tf_timeout", self.tf_timeout, 0.0)


class DistanceAngleNode:
    def __init__(self):
        self.cfg = params.load(NodeConfig, ExtractionConfig)
        self.extractor = DistanceAngleExtractor(params.load(ExtractionConfig, NodeConfig))
        self.reader = FrameReader(self.cfg.camera_frame, self.cfg.odom_frame, self.cfg.base_frame,
                                  self.cfg.tf_timeout)
        self.pub = Publisher("distance_angle", DistanceAngle, queue_size=10)
        self.seen = False
        self.sub = rospy.Subscriber("ar_pose_marker", AlvarMarkers, self.on_markers, queue_size=5,
                                    tcp_nodelay=True)

    def on_markers(self, msg):
        marker = next((m for m in msg.markers if m.id == self.cfg.marker_id), None)
        if marker is None:
            return
        if marker.confidence == 0 and self.extractor.config.orientation_source == "tag":
            # the detector could not tell the pose from its mirror image: rotation unusable
            rospy.logwarn_throttle(5.0, "distance_angle: ambiguous tag rotation, frame skipped")
            return
        stamp = marker_stamp(marker, msg)
        try:
            t_cam_tag = self.reader.tag_in_camera(marker, msg)
            yaw = float("nan")
            if self.extractor.config.orientation_source == "odom":
                yaw = self.reader.odom_yaw(stamp)
            da = self.extractor.update(t_cam_tag, yaw)
        except TF_ERRORS as e:
            rospy.logwarn_throttle(2.0, "distance_angle: no transform at the marker's stamp: %s" % e)
            return
        except (InvalidPose, ValueError) as e:
            rospy.logwarn_throttle(2.0, "distance_angle: tag pose rejected: %s" % e)
            return
        if not self.seen:
            rospy.loginfo("distance_angle: tag %d seen at %.2f m, angle %.1f deg, orientation %.1f deg",
                          marker.id, da.distance, math.degrees(da.angle), math.degrees(da.orientation))
            self.seen = True
        out = DistanceAngle(distance=da.distance, angle=da.angle, orientation=da.orientation)
        out.header.stamp = stamp
        out.header.frame_id = self.cfg.camera_frame
        rospy.logdebug("distance %.3f m angle %.4f rad orientation %.4f rad",
                       da.distance, da.angle, da.orientation)
        self.pub.publish(out)

#!/usr/bin/env python3
"""rostest: the detector's pose of the rendered tag is within a stated error of ground truth.

For each start pose in turn this node launches the simulation (launch/includes/sim.launch.xml,
a static robot: no cmd_vel) and two detectors on its camera (launch/includes/detector.launch.xml):
one with publish_ambiguous off on ``ar_pose_marker`` and one with it on (the default) on
``flagged/ar_pose_marker``. It collects FRAMES frames of both and compares every marker with the
truth from tf at the image stamp: world -> station (static, from the bridge) composed with the
tag on the station (T_STATION_TAG from urdf/station.urdf; tag z = station x, tag x = station y,
tag y = up) and world -> camera_link_optical (bridge odom + robot_state_publisher).

Checked: every published position is within POSITION_TOL_FRACTION of the distance; every pose
published with confidence > 0 is within YAW_TOL (never a mirrored solution); an ambiguous pose
appears only on the flagged topic, with confidence 0 and a good position; and at the first two
poses (tag 0.9 m straight ahead, where IPPE_SQUARE alone gives NaN; 1.5 m seen 26 deg obliquely)
every frame carries the pose. At the third (2.3 m, 14 deg off) the rendered tag is ambiguous:
the better IPPE solution there is the mirrored one, 26 deg off, which must not get out.
"""
import math
import time
import unittest

import numpy as np
import roslaunch
import rospy
import rostest
import tf2_ros

from visualization_msgs.msg import Marker

from autocharge import geometry
from autocharge.msg import AlvarMarkers
from autocharge.robot_model import package_station
from autocharge.ros.conversions import pose_to_matrix, transform_to_matrix

# base_link start poses in world (x [m], y [m], yaw [rad]; the tag is at x = -0.04 facing -x)
# and the fraction of frames in which the default detector must publish the tag's pose
START_POSES = [((-1.0, 0.0, 0.0), 1.0), ((-1.5, 0.6, -0.45), 1.0), ((-2.3, -0.5, 0.25), 0.0)]
FRAMES = 10                   # camera frames compared at each pose
POSITION_TOL_FRACTION = 0.02  # [-] of the camera-to-tag distance (2 cm at 1 m)
YAW_TOL = math.radians(3.0)   # [rad] direction of the tag normal in the floor plane
MARKER_ID = 0
OPTICAL_FRAME = "camera_link_optical"
WAIT = 90.0                   # [s] wall clock for the simulation to start and send the frames
TF_WAIT = 5.0                 # [s] wall clock for a confident pose's tf after its marker message
TOPICS = ("ar_pose_marker", "flagged/ar_pose_marker")
TAG_SIZE = 0.15               # [m] marker_size 15 cm of config/detector.yaml

LAUNCH = """<launch>
  <include file="$(find autocharge)/launch/includes/sim.launch.xml">
    <arg name="start_x" value="%g"/> <arg name="start_y" value="%g"/>
    <arg name="start_yaw" value="%g"/>
    <arg name="lockstep" value="false"/> <arg name="pace" value="0"/>
  </include>
  <include file="$(find autocharge)/launch/includes/detector.launch.xml">
    <arg name="publish_ambiguous" value="false"/>
  </include>
  <group ns="flagged">
    <include file="$(find autocharge)/launch/includes/detector.launch.xml">
      <arg name="camera_image" value="/camera/image_raw"/>
      <arg name="camera_info" value="/camera/camera_info"/>
      <arg name="publish_ambiguous" value="true"/>
    </include>
  </group>
</launch>"""

# the tag in the station frame (urdf/station.urdf's tag_joint: tag z = station x, tag x =
# station y, tag y = up, its centre at the camera's height)
T_STATION_TAG = package_station().T_station_tag()


def floor_yaw(r_optical_tag):
    """Direction [rad] of the tag normal in the camera's floor plane (optical x right, z ahead)."""
    n = r_optical_tag[:, 2]
    return math.atan2(n[0], -n[2])


class DetectorAccuracy(unittest.TestCase):

    def run_pose(self, x, y, yaw):
        """Launch sim + detectors at (x, y, yaw); return {topic: [(msg, T_optical_tag truth,
        T_optical_tag from tf ar_marker_<id> or None)]} for the frames both topics got (the
        first two skipped: they may predate tf), and the rviz markers received."""
        launch = roslaunch.parent.ROSLaunchParent(
            roslaunch.rlutil.get_or_generate_uuid(None, False), [],
            roslaunch_strs=[LAUNCH % (x, y, yaw)])
        buffer = tf2_ros.Buffer(rospy.Duration(120.0))
        listener = tf2_ros.TransformListener(buffer)
        got = {topic: {} for topic in TOPICS}
        subs = [rospy.Subscriber(topic, AlvarMarkers,
                                 lambda msg, g=got[topic]: g.setdefault(msg.header.stamp, msg),
                                 queue_size=50) for topic in TOPICS]
        boxes = []
        subs.append(rospy.Subscriber("visualization_marker", Marker, boxes.append, queue_size=50))
        launch.start()
        try:
            deadline = time.monotonic() + WAIT
            stamps = []
            while time.monotonic() < deadline:
                stamps = sorted(set(got[TOPICS[0]]) & set(got[TOPICS[1]]))
                if len(stamps) >= FRAMES + 2:
                    break
                time.sleep(0.1)
            out = {topic: [] for topic in TOPICS}
            t_world_station = transform_to_matrix(buffer.lookup_transform(
                "world", "station", rospy.Time(0), rospy.Duration(5.0)).transform)
            for stamp in stamps[2:FRAMES + 2]:
                t_world_optical = transform_to_matrix(buffer.lookup_transform(
                    "world", OPTICAL_FRAME, stamp, rospy.Duration(5.0)).transform)
                truth = geometry.invert(t_world_optical) @ t_world_station @ T_STATION_TAG
                tag_tf = None
                # a confident pose's tf comes on /tf, another connection than the markers':
                # waited for (a busy machine delivers it later); an ambiguous one has none
                confident = any(m.id == MARKER_ID for m in got[TOPICS[0]][stamp].markers)
                if buffer.can_transform(OPTICAL_FRAME, "ar_marker_%d" % MARKER_ID, stamp,
                                        rospy.Duration(TF_WAIT if confident else 0.0)):
                    tag_tf = transform_to_matrix(buffer.lookup_transform(
                        OPTICAL_FRAME, "ar_marker_%d" % MARKER_ID, stamp).transform)
                for topic in TOPICS:
                    out[topic].append((got[topic][stamp], truth, tag_tf))
            return out, boxes
        finally:
            for sub in subs:
                sub.unregister()
            listener.unregister()
            launch.shutdown()

    def check_marker(self, where, msg, truth):
        """Position and (for confidence > 0) yaw of the tag in ``msg`` against ``truth``;
        returns the marker's confidence, or None when the tag is not in the message."""
        self.assertEqual(msg.header.frame_id, OPTICAL_FRAME)
        markers = [m for m in msg.markers if m.id == MARKER_ID]
        if not markers:
            return None
        m = markers[0]
        self.assertEqual(m.header.stamp, msg.header.stamp)
        self.assertEqual(m.pose.header.frame_id, OPTICAL_FRAME)
        t = pose_to_matrix(m.pose.pose)
        distance = float(np.linalg.norm(truth[:3, 3]))
        err = float(np.linalg.norm(t[:3, 3] - truth[:3, 3]))
        yaw_err = abs(geometry.angle_diff(floor_yaw(t[:3, :3]), floor_yaw(truth[:3, :3])))
        rospy.loginfo("%s: tag at %.3f m, position error %.1f mm, yaw error %.2f deg, "
                      "confidence %d", where, distance, err * 1e3, math.degrees(yaw_err),
                      m.confidence)
        self.assertLess(err, POSITION_TOL_FRACTION * distance,
                        "%s: position error %.1f mm at %.2f m" % (where, err * 1e3, distance))
        if m.confidence > 0:
            self.assertLess(yaw_err, YAW_TOL, "%s: yaw error %.2f deg with confidence %d"
                            % (where, math.degrees(yaw_err), m.confidence))
        return m.confidence

    def test_pose_against_ground_truth(self):
        for (x, y, yaw), min_posed in START_POSES:
            frames, boxes = self.run_pose(x, y, yaw)
            where = "start (%.2f, %.2f, %.2f)" % (x, y, yaw)
            self.assertEqual(len(frames[TOPICS[0]]), FRAMES, "%s: too few frames" % where)
            posed = 0
            for (strict, truth, tag_tf), (flagged, _, _) in zip(frames[TOPICS[0]],
                                                                 frames[TOPICS[1]]):
                c_strict = self.check_marker(where + " " + TOPICS[0], strict, truth)
                c_flagged = self.check_marker(where + " " + TOPICS[1], flagged, truth)
                self.assertIsNotNone(c_flagged, "%s: tag missing on %s" % (where, TOPICS[1]))
                if c_strict is None:     # withheld as ambiguous: flagged, not dropped, not on tf
                    self.assertEqual(c_flagged, 0)
                    self.assertIsNone(tag_tf, "%s: an ambiguous pose went out on tf" % where)
                else:
                    posed += 1
                    self.assertGreater(c_strict, 0)
                    self.assertEqual(c_flagged, c_strict)
                    # tf ar_marker_<id> is the same pose, in the image's frame
                    self.assertIsNotNone(tag_tf, "%s: no tf ar_marker_%d" % (where, MARKER_ID))
                    self.assertTrue(np.allclose(tag_tf, pose_to_matrix(strict.markers[0].pose.pose),
                                                atol=1e-6))
            self.assertGreaterEqual(posed, min_posed * FRAMES,
                                    "%s: tag pose in only %d of %d frames" % (where, posed, FRAMES))
            if posed:   # the rviz box: tag-sized, on the tag, in the image's frame
                box = boxes[-1]
                self.assertEqual((box.ns, box.id, box.type), ("ar_markers", MARKER_ID, Marker.CUBE))
                self.assertEqual(box.header.frame_id, OPTICAL_FRAME)
                self.assertAlmostEqual(box.scale.x, TAG_SIZE)
                self.assertAlmostEqual(box.scale.y, TAG_SIZE)
                self.assertLess(box.scale.z, 0.2 * TAG_SIZE)


if __name__ == "__main__":
    rospy.init_node("test_detector_accuracy")
    rostest.rosrun("autocharge", "detector_accuracy", DetectorAccuracy)

#!/usr/bin/env python3
"""rostest: the tag_detector node scored on a bag of independent test images.

The test writes COUNT images of autocharge.testing.synthetic (a printed 36h11 tag at a known pose,
0.3-3.5 m, yaw up to 60 deg, a quarter at the image border, clean / noise / blur) into a bag in
a temporary directory, one frame every FRAME_SPACING seconds of bag time (longer than the
detector's max_track_age: the images are unrelated, so no frame may serve as the next one's
prior), each with its camera_info, and plays it with ``rosbag play`` into the node launched by
detector_bag.test. Every ar_pose_marker message is matched to its image by stamp.

Checked: the node answers nearly every frame (MIN_ANSWERED: transport, not detection); issue
9's bars on what it publishes (pose for MIN_FOUND of the tags, median range bias, translation
medians per range band, no confident pose more than 10 deg off); for each marker an
ar_marker_0/pose message of the same stamp and pose, with a symmetric, positive semi-definite
covariance whose orientation part is wider for the untrusted (confidence 0) poses.
"""
import os
import shutil
import subprocess
import tempfile
import time
import unittest

import numpy as np
import rosbag
import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from sensor_msgs.msg import CameraInfo

from autocharge.testing import synthetic
from autocharge.msg import AlvarMarkers
from autocharge.ros.conversions import numpy_to_image, pose_to_matrix, sec_to_stamp

COUNT = 150                   # images in the bag
SEED = 21
FRAME_SPACING = 1.0           # [s] bag time between frames (> max_track_age 0.5 s)
PLAY_RATE = 8.0               # [-] rosbag play -r: 8 frames a second of wall time
FRAME = "camera_link_optical"
MIN_ANSWERED = 0.95           # [-] frames the node must answer (dropped in transport)
MIN_FOUND = 0.99              # [-] issue 9: answered frames with the tag's pose
MAX_RANGE_BIAS = 0.001        # [-]
MAX_TRANSLATION = {(0.0, 1.0): 0.001, (1.0, 2.0): 0.005, (2.0, 3.5): 0.015}   # [m] medians
POSE_TOL = 1e-6               # [m] marker and covariance message carry the same pose
WAIT = 60.0                   # [s] wall clock for the last answer after the play ends


def write_bag(path, k):
    """Bag of the test images; returns {stamp [s]: T_optical_tag truth}."""
    info = CameraInfo(width=synthetic.WIDTH, height=synthetic.HEIGHT,
                      distortion_model="plumb_bob", D=[0.0] * 5, K=k.ravel().tolist(),
                      R=np.eye(3).ravel().tolist(),
                      P=np.column_stack([k, np.zeros(3)]).ravel().tolist())
    info.header.frame_id = FRAME
    truth = {}
    with rosbag.Bag(path, "w") as bag:
        for i, (t_true, _, image) in enumerate(synthetic.image_set(COUNT, SEED, k)):
            t = 1.0 + FRAME_SPACING * i
            stamp = sec_to_stamp(t)
            info.header.stamp = stamp
            bag.write("/camera/camera_info", info, stamp)
            bag.write("/camera/image_raw", numpy_to_image(image, "mono8", stamp, FRAME), stamp)
            truth[round(t, 6)] = t_true
    return truth


class DetectorBag(unittest.TestCase):

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="detector_bag_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_bag_of_test_images(self):
        k = synthetic.camera_matrix()
        path = os.path.join(self.dir, "tags.bag")
        truth = write_bag(path, k)
        markers, covariances = {}, {}
        subs = [rospy.Subscriber("ar_pose_marker", AlvarMarkers,
                                 lambda m: markers.setdefault(round(m.header.stamp.to_sec(), 6), m),
                                 queue_size=COUNT),
                rospy.Subscriber("ar_marker_0/pose", PoseWithCovarianceStamped,
                                 lambda m: covariances.setdefault(
                                     round(m.header.stamp.to_sec(), 6), m), queue_size=COUNT)]
        # -d: wait after advertising, so the node is connected before the first frame
        subprocess.run(["rosbag", "play", "-q", "-d", "2", "-r", str(PLAY_RATE), path],
                       check=True, timeout=COUNT / PLAY_RATE * FRAME_SPACING + 60)
        deadline = time.monotonic() + WAIT
        last = max(truth)
        while last not in markers and time.monotonic() < deadline:
            time.sleep(0.1)
        for sub in subs:
            sub.unregister()

        answered = [t for t in truth if t in markers]
        self.assertGreaterEqual(len(answered), MIN_ANSWERED * COUNT,
                                "node answered %d of %d frames" % (len(answered), COUNT))
        results = []
        rot_var = {True: [], False: []}
        for t in answered:
            msg = markers[t]
            self.assertEqual(msg.header.frame_id, FRAME)
            found = [m for m in msg.markers if m.id == 0]
            if not found:
                results.append((truth[t], None, False))
                continue
            m = found[0]
            pose = pose_to_matrix(m.pose.pose)
            results.append((truth[t], pose, m.confidence > 0))
            cov_msg = covariances.get(t)
            if cov_msg is None:        # a covariance message lost in transport: not scored
                continue
            self.assertEqual(cov_msg.header.frame_id, FRAME)
            self.assertLess(np.abs(pose_to_matrix(cov_msg.pose.pose) - pose).max(), POSE_TOL)
            cov = np.array(cov_msg.pose.covariance).reshape(6, 6)
            self.assertTrue(np.all(np.isfinite(cov)) and np.allclose(cov, cov.T))
            self.assertGreaterEqual(np.linalg.eigvalsh(cov).min(), -1e-12)
            rot_var[m.confidence > 0].append(np.trace(cov[3:, 3:]))
        s = synthetic.score_poses(results)
        rospy.loginfo("detector_bag:\n%s", synthetic.format_score(s))
        self.assertGreaterEqual(s["found"], MIN_FOUND)
        self.assertLessEqual(abs(s["range_bias"]), MAX_RANGE_BIAS)
        for band, limit in MAX_TRANSLATION.items():
            n, median = s["translation"][band]
            self.assertGreater(n, 10, band)
            self.assertLessEqual(median, limit, "%s: median %.2f mm" % (band, median * 1e3))
        self.assertEqual(s["wrong_confident"], 0)
        # an untrusted orientation says so in its covariance
        self.assertTrue(rot_var[False], "no untrusted pose in the set: nothing compared")
        self.assertGreater(np.median(rot_var[False]), 10 * np.median(rot_var[True]))


if __name__ == "__main__":
    rospy.init_node("test_detector_bag")
    rostest.rosrun("autocharge", "detector_bag", DetectorBag)

"""The tag code on Debian 12's own OpenCV (python3-opencv 4.6, the rosdep key's), which lacks
cv2.aruco.ArucoDetector and generateImageMarker: detection and tag pictures go through
cv2.aruco's older API there (autocharge.perception.tag_image). Run with /usr/bin/python3 outside the venv,
whose pinned opencv-python-headless is 4.7 or later."""
import json
import os
import subprocess

import numpy as np
import pytest

from autocharge.perception import tag_image

DEBIAN_PYTHON = "/usr/bin/python3"
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "src")
# (x right, y down, z ahead [m], yaw [rad]) of the tag in the optical frame
POSES = ((0.05, 0.02, 0.8, 0.4), (-0.2, 0.05, 1.6, -0.3), (0.3, -0.1, 2.5, 0.2))
POSITION_TOL = 0.005   # [m] (the detector's median error at 2.5 m is under 1 mm)

SCRIPT = """
import json, sys
sys.path.insert(0, sys.argv[1])
import cv2, numpy as np
from autocharge.testing import synthetic
from autocharge.perception import tag_image
from autocharge.perception.detector import TagDetector
K = synthetic.camera_matrix()
out = {"version": cv2.__version__, "modern": hasattr(cv2.aruco, "ArucoDetector"),
       "bitmap": tag_image.tag_bitmap(cell_px=4)[0].tolist(), "poses": []}
detector = TagDetector()
for x, y, z, yaw in json.loads(sys.argv[2]):
    truth = synthetic.tag_pose(x, y, z, yaw)
    dets = [d for d in detector.detect(synthetic.render_tag(truth, K, noise_stddev=0.01), K)
            if d.id == 0]
    out["poses"].append(dets[0].T_best[:3, 3].tolist() if dets else None)
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def legacy():
    proc = subprocess.run([DEBIAN_PYTHON, "-s", "-c", SCRIPT, SRC, json.dumps(POSES)],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120,
                          env={"PATH": os.environ.get("PATH", "")})  # no venv, no ROS
    assert proc.returncode == 0, proc.stderr.decode()[-3000:]
    return json.loads(proc.stdout.decode().splitlines()[-1])


def test_it_is_the_old_opencv(legacy):
    major, minor = (int(v) for v in legacy["version"].split(".")[:2])
    assert (major, minor) < (4, 7) and not legacy["modern"], legacy["version"]


def test_the_tag_picture_is_the_same_on_both_apis(legacy):
    assert np.array_equal(np.array(legacy["bitmap"], np.uint8), tag_image.tag_bitmap(cell_px=4)[0])


def test_tags_are_found_at_their_pose(legacy):
    for (x, y, z, _), found in zip(POSES, legacy["poses"]):
        assert found is not None, (x, y, z)
        assert np.linalg.norm(np.subtract(found, (x, y, z))) <= POSITION_TOL, (found, (x, y, z))

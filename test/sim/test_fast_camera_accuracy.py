"""The fast renderer's frames are as good as an ideal camera allows: the project's detector reads
the same range from them as from an independent rendering of the same tag at the same pose (an
exact homography, supersampled 8x8 and box-filtered: autocharge.testing.synthetic), pasted over the
frame so that everything around the tag is identical. Ground truth comes from the world's link
poses."""
import math

import numpy as np
import pybullet as p
import pytest

from autocharge import geometry as g
from autocharge.testing import synthetic
from autocharge.perception.detector import TagDetector
from autocharge.docking.database import Dock
from autocharge.robot_model import package_robot

RANGE_AGREEMENT = 0.002   # [-] |range(fast) - range(reference)| / true range (issue bar 0.2 %)
RANGE_TRUTH_TOL = 0.03    # [-] the reference against the true range: a sanity bound (the
#                           detector's own error, up to 2 % at 2.5 m with cv2's corners)
CAMERA_X = package_robot().camera_x  # [m] camera_link_optical ahead of base_link (the URDF's)
TAG_X = Dock().x          # [m] world x of the default station's tag face (the tag faces -x)
HAIR = 0.0005             # [m] the picture is drawn this far in front of the tag frame
# samples per pixel edge of the reference: 1/32 px steps, well below the bar at 3 m
REFERENCE_SUPERSAMPLING = 32
GRAY = np.array([0.299, 0.587, 0.114])  # cv2's RGB -> gray weights


def place_camera(world, distance, bearing):
    """Put the robot so that the optical centre is ``distance`` [m] from the tag centre, at
    ``bearing`` [rad] from the tag's perpendicular line, looking straight at the tag."""
    cam_x = TAG_X - distance * math.cos(bearing)
    cam_y = distance * math.sin(bearing)
    yaw = math.atan2(-cam_y, TAG_X - cam_x)
    z = world.base_pose()[2, 3]
    p.resetBasePositionAndOrientation(world.robot, [cam_x - CAMERA_X * math.cos(yaw),
                                                    cam_y - CAMERA_X * math.sin(yaw), z],
                                      g.quaternion_from_yaw(yaw), physicsClientId=world.client)


def tag_in_camera(world):
    """T_optical_picture: the tag frame as drawn, in the camera's optical frame."""
    return g.invert(world.camera_pose()) @ world.tag_pose() @ g.transform((0, 0, HAIR), (0, 0, 0, 1))


def picture_and_background(world):
    """(dark, light) gray levels [0, 1] of the tag picture as the fast renderer shades it, and
    the gray frame rendered without the picture (what the reference paints its tag over)."""
    camera = world._camera  # autocharge.sim.camera.WorldCamera; its raster FastCamera inside
    picture = next(s for s in camera._solids if s.outlines)
    levels = (float(GRAY @ np.array(picture.dark)) / 255.0,
              float(GRAY @ np.array(picture.colours[0])) / 255.0)
    others = [s for s in camera._solids if s is not picture]
    rgb = camera._camera.render(others, world.camera_pose())
    return levels, (rgb.astype(float) @ GRAY).round().astype(np.uint8)


@pytest.mark.parametrize("distance", [0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
@pytest.mark.parametrize("bearing_deg", [0.0, 30.0])
def test_range_agrees_with_an_independent_rendering(make_world, distance, bearing_deg):
    world = make_world(camera_renderer="fast")
    place_camera(world, distance, math.radians(bearing_deg))
    frame = world.render()
    t_true = tag_in_camera(world)
    (dark, light), background = picture_and_background(world)
    reference = synthetic.render_tag(t_true, world.K, frame.shape[1], frame.shape[0],
                                     background=background, black=dark, white=light,
                                     supersampling=REFERENCE_SUPERSAMPLING)
    detector = TagDetector()
    true_range = float(np.linalg.norm(t_true[:3, 3]))
    ranges = []
    for image in (frame, reference):
        found = detector.detect(image, world.K, np.zeros(5))
        assert len(found) == 1 and found[0].T_best is not None, found
        ranges.append(float(np.linalg.norm(found[0].T_best[:3, 3])))
    fast, ref = ranges
    assert abs(fast - ref) / true_range < RANGE_AGREEMENT, (fast, ref, true_range)
    assert abs(ref - true_range) / true_range < RANGE_TRUTH_TOL

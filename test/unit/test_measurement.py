"""Distance, angle, orientation (thesis 4.2.1) on hand-built geometries.

World as in the simulation: the tag faces -x from x = 0, tag frame z = world -x, x = world -y,
y = world +z; odom = world, so initial_orientation = 0 and epsilon = robot yaw.
"""
import math

import numpy as np
import pytest

from autocharge import geometry as g
from autocharge.config import ConfigError
from autocharge.docking.measurement import (DistanceAngleExtractor, ExtractionConfig, InvalidPose,
                                   tag_orientation)

TOL = 1e-9  # [m] / [rad]

# tag in world: rotation with columns x_tag = -y_w, y_tag = +z_w, z_tag = -x_w
R_WORLD_TAG = np.array([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], dtype=float)
T_WORLD_TAG = np.eye(4)
T_WORLD_TAG[:3, :3] = R_WORLD_TAG
T_WORLD_TAG[:3, 3] = (0.0, 0.0, 0.1)


def tag_in_camera(cam_x, cam_y, yaw):
    """Tag pose in camera_link for a camera at (cam_x, cam_y, 0.1) with heading yaw."""
    t_world_cam = g.transform((cam_x, cam_y, 0.1), g.quaternion_from_yaw(yaw))
    return g.invert(t_world_cam) @ T_WORLD_TAG


def test_on_the_line_facing_the_tag():
    da = DistanceAngleExtractor().update(tag_in_camera(-2.0, 0.0, 0.0), 0.0)
    assert da.distance == pytest.approx(2.0, abs=TOL)
    assert da.angle == pytest.approx(0.0, abs=TOL)
    assert da.orientation == pytest.approx(0.0, abs=TOL)


@pytest.mark.parametrize("cam_y, yaw", [(0.5, 0.0), (0.5, -0.3), (0.5, 0.2), (-0.7, 0.25),
                                        (-0.7, -0.1)])
def test_angle_is_the_bearing_from_the_perpendicular_line(cam_y, yaw):
    da = DistanceAngleExtractor().update(tag_in_camera(-2.0, cam_y, yaw), yaw)
    # camera at world y = cam_y: tag-frame x = -cam_y, so theta = atan2(-cam_y, 2)
    assert da.angle == pytest.approx(math.atan2(-cam_y, 2.0), abs=TOL)
    assert da.distance == pytest.approx(math.hypot(2.0, cam_y), abs=TOL)
    assert da.orientation == pytest.approx(yaw, abs=TOL)


def test_left_side_is_negative_angle_as_in_figure_4_16():
    # robot on the left of the line (world +y when facing +x), turned counterclockwise
    da = DistanceAngleExtractor().update(tag_in_camera(-2.0, 0.4, 0.1), 0.1)
    assert da.angle < 0 and da.orientation > 0


def test_initial_orientation_is_added_to_the_odometry_yaw():
    ex = DistanceAngleExtractor(ExtractionConfig(initial_orientation=0.3))
    da = ex.update(tag_in_camera(-2.0, 0.0, 0.3), robot_yaw=0.0)
    assert da.orientation == pytest.approx(0.3, abs=TOL)
    assert da.angle == pytest.approx(0.0, abs=TOL)


def test_orientation_from_the_tag_matches_the_truth():
    ex = DistanceAngleExtractor(ExtractionConfig(orientation_source="tag"))
    for yaw in (-0.5, 0.0, 0.35):
        da = ex.update(tag_in_camera(-1.5, 0.3, yaw), robot_yaw=float("nan"))
        assert da.orientation == pytest.approx(yaw, abs=TOL)
        assert da.angle == pytest.approx(math.atan2(-0.3, 1.5), abs=TOL)
    assert tag_orientation(tag_in_camera(-1.0, 0.0, 0.0)) == pytest.approx(0.0, abs=TOL)


def test_orientation_wraps():
    ex = DistanceAngleExtractor(ExtractionConfig(initial_orientation=3.0))
    da = ex.update(tag_in_camera(-2.0, 0.0, 0.0), robot_yaw=0.5)
    assert da.orientation == pytest.approx(3.5 - 2 * math.pi, abs=TOL)


def test_bad_input():
    ex = DistanceAngleExtractor()
    bad = tag_in_camera(-2.0, 0.0, 0.0)
    bad[0, 3] = float("nan")
    with pytest.raises(InvalidPose):
        ex.update(bad, 0.0)
    with pytest.raises(InvalidPose):
        ex.update(tag_in_camera(-2.0, 0.0, 0.0), float("inf"))
    with pytest.raises(InvalidPose, match="behind"):
        ex.update(tag_in_camera(-2.0, 0.0, math.pi), math.pi)
    with pytest.raises(InvalidPose, match="max_distance"):
        ex.update(tag_in_camera(-9.0, 0.0, 0.0), 0.0)
    with pytest.raises(ConfigError, match="orientation_source"):
        ExtractionConfig(orientation_source="gps")

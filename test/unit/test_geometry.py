"""Angles, quaternions and transforms against hand-computed values."""
import math

import numpy as np
import pytest

from autocharge import geometry as g

TOL = 1e-12


@pytest.mark.parametrize("a, expected", [(0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi),
                                         (3 * math.pi / 2, -math.pi / 2), (7.0, 7.0 - 2 * math.pi),
                                         (-4.0, -4.0 + 2 * math.pi)])
def test_wrap_angle(a, expected):
    assert g.wrap_angle(a) == pytest.approx(expected, abs=TOL)


def test_angle_diff_crosses_pi():
    assert g.angle_diff(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(-0.2, abs=TOL)


def test_circular_mean_is_not_arithmetic():
    # +179 deg and -179 deg average to 180 deg, not 0
    m = g.circular_mean([math.radians(179), math.radians(-179)])
    assert abs(g.wrap_angle(m - math.pi)) < 1e-9


def test_yaw_quaternion_by_hand():
    q = g.quaternion_from_yaw(math.pi / 2)
    assert q == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)), abs=TOL)
    assert g.yaw_from_quaternion(q) == pytest.approx(math.pi / 2, abs=TOL)


def test_euler_round_trip_and_matrix():
    rpy = (0.1, -0.2, 2.5)
    q = g.quaternion_from_euler(*rpy)
    assert g.euler_from_quaternion(q) == pytest.approx(rpy, abs=1e-12)
    r = g.quaternion_to_matrix(q)
    assert r @ r.T == pytest.approx(np.eye(3), abs=1e-12)
    q2 = g.matrix_to_quaternion(r)
    assert abs(abs(np.dot(q, q2)) - 1.0) < 1e-12


def test_rotation_matrix_of_90_deg_about_z():
    r = g.quaternion_to_matrix(g.quaternion_from_yaw(math.pi / 2))
    assert r @ np.array([1.0, 0, 0]) == pytest.approx([0.0, 1.0, 0.0], abs=TOL)


def test_optical_frame_rotation():
    # camera_link -> camera_link_optical, rpy (-pi/2, 0, -pi/2): optical z = body x
    r = g.quaternion_to_matrix(g.quaternion_from_euler(-math.pi / 2, 0, -math.pi / 2))
    assert r[:, 2] == pytest.approx([1, 0, 0], abs=TOL)   # z forward
    assert r[:, 0] == pytest.approx([0, -1, 0], abs=TOL)  # x right
    assert r[:, 1] == pytest.approx([0, 0, -1], abs=TOL)  # y down


def test_transform_compose_and_invert():
    a = g.planar_transform(1.0, 2.0, math.pi / 2)
    b = g.planar_transform(0.5, 0.0, 0.0)
    ab = a @ b
    assert ab[:3, 3] == pytest.approx([1.0, 2.5, 0.0], abs=TOL)
    assert g.invert(ab) @ ab == pytest.approx(np.eye(4), abs=TOL)
    t, q = g.transform_parts(ab)
    assert t == pytest.approx((1.0, 2.5, 0.0), abs=TOL)
    assert g.yaw_from_quaternion(q) == pytest.approx(math.pi / 2, abs=TOL)


def test_degenerate_quaternion_is_an_error():
    with pytest.raises(ValueError):
        g.quaternion_to_matrix((0, 0, 0, 0))
    with pytest.raises(ValueError):
        g.yaw_from_quaternion((float("nan"), 0, 0, 1))


def test_pose2d_compose_and_inverse_by_hand():
    # frame a at (1, 2) turned +90 deg; a point 1 m ahead of a (on its x axis) is at (1, 3)
    a = g.Pose2D(1.0, 2.0, math.pi / 2)
    p = g.compose(a, g.Pose2D(1.0, 0.0, 0.5))
    assert (p.x, p.y, p.yaw) == pytest.approx((1.0, 3.0, math.pi / 2 + 0.5), abs=TOL)
    # inverse: a's x axis is the parent's +y, its y axis the parent's -x, so the parent's
    # origin, 2 m below and 1 m left of a in the parent, lies 2 m behind a and 1 m to its left
    i = g.inverse(a)
    assert (i.x, i.y, i.yaw) == pytest.approx((-2.0, 1.0, -math.pi / 2), abs=TOL)
    e = g.compose(a, i)
    assert (e.x, e.y, e.yaw) == pytest.approx((0.0, 0.0, 0.0), abs=TOL)


def test_pose2d_compose_matches_the_4x4_transforms():
    a, b = g.Pose2D(0.3, -1.2, 2.9), g.Pose2D(-0.7, 0.4, -2.5)
    p = g.compose(a, b)
    t = g.planar_transform(*a) @ g.planar_transform(*b)
    assert (p.x, p.y) == pytest.approx((t[0, 3], t[1, 3]), abs=TOL)
    assert p.yaw == pytest.approx(math.atan2(t[1, 0], t[0, 0]), abs=TOL)

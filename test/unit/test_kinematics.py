"""Differential-drive kinematics (autocharge.kinematics) against hand-computed values."""
import math

import pytest

from autocharge.geometry import Pose2D
from autocharge.kinematics import arc_step, body_twist, wheel_speeds

TOL = 1e-12


def test_wheel_speeds_and_body_twist_are_inverse():
    # v = 0.1 m/s, w = 1 rad/s, separation 0.14 m, radius 0.0325 m:
    # rims 0.1 -+ 0.07 m/s, i.e. 0.03 / 0.0325 and 0.17 / 0.0325 rad/s
    wl, wr = wheel_speeds(0.1, 1.0, 0.14, 0.0325)
    assert (wl, wr) == pytest.approx((0.03 / 0.0325, 0.17 / 0.0325), abs=TOL)
    assert body_twist(wl, wr, 0.14, 0.0325) == pytest.approx((0.1, 1.0), abs=TOL)


def test_arc_step_by_hand():
    # straight: 0.5 m along heading 90 deg
    p = arc_step(Pose2D(1.0, 2.0, math.pi / 2), 0.5, 0.0)
    assert (p.x, p.y, p.yaw) == pytest.approx((1.0, 2.5, math.pi / 2), abs=TOL)
    # a quarter circle of radius 1 (ds = pi/2, turn pi/2) from the origin facing +x ends at
    # (1, 1) facing +y: the chord sqrt(2) at 45 deg
    p = arc_step(Pose2D(0.0, 0.0, 0.0), math.pi / 2, math.pi / 2)
    assert (p.x, p.y, p.yaw) == pytest.approx((1.0, 1.0, math.pi / 2), abs=TOL)
    # turning on the spot moves nothing
    p = arc_step(Pose2D(0.3, 0.4, 0.0), 0.0, -1.0)
    assert (p.x, p.y, p.yaw) == pytest.approx((0.3, 0.4, -1.0), abs=TOL)

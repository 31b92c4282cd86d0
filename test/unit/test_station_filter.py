"""The station pose filter (autocharge.docking.station_filter) against hand-computed values."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.docking.measurement import DistanceAngle
from autocharge.geometry import Pose2D
from autocharge.docking.station_filter import (PoseFilterConfig, StationPoseFilter, base_in_station,
                                    camera_in_station, station_in_odom)

TOL = 1e-9          # [m, rad] exact arithmetic, only rounding
CAMERA_X = 0.04     # [m] camera ahead of base_link (urdf/robot.urdf)


def pose_approx(p, expected, tol=TOL):
    assert p.x == pytest.approx(expected[0], abs=tol)
    assert p.y == pytest.approx(expected[1], abs=tol)
    assert math.cos(p.yaw - expected[2]) == pytest.approx(1.0, abs=tol)  # same angle, mod 2 pi


def test_camera_and_base_on_the_line_facing_the_tag():
    # d = 1 m, on the line, facing the tag: camera at (1, 0) heading pi, base 0.04 m behind it
    pose_approx(camera_in_station(DistanceAngle(1.0, 0.0, 0.0)), (1.0, 0.0, math.pi))
    pose_approx(base_in_station(DistanceAngle(1.0, 0.0, 0.0), CAMERA_X), (1.04, 0.0, math.pi))


def test_station_in_odom_turns_with_the_robot():
    # station 1.04 m straight ahead of base_link, its x axis pointing back at the robot; the
    # robot at (1, 2) heading +90 deg in odom: station at (1, 2 + 1.04), yaw 90 + 180 = -90 deg
    pose_approx(station_in_odom(DistanceAngle(1.0, 0.0, 0.0), Pose2D(1.0, 2.0, math.pi / 2), CAMERA_X),
                (1.0, 3.04, -math.pi / 2))


def test_station_in_odom_off_the_line_by_hand():
    # d = 1, theta = 0.1, epsilon = 0.05: camera at (cos 0.1, sin 0.1) = (0.995004, 0.099833),
    # heading pi + 0.05; base 0.04 m behind: (1.034954, 0.101833). Station in base_link: rotate
    # -(base position) by -(pi + 0.05) = pi - 0.05 (cos -0.998750, sin 0.049979):
    #   x = 0.998750 * 1.034954 + 0.049979 * 0.101833 = 1.038750
    #   y = -0.049979 * 1.034954 + 0.998750 * 0.101833 = 0.049979
    # yaw pi - 0.05. The tag shows at bearing theta - epsilon = 0.05 rad: left of the image centre.
    p = station_in_odom(DistanceAngle(1.0, 0.1, 0.05), Pose2D(0.0, 0.0, 0.0), CAMERA_X)
    pose_approx(p, (1.038750, 0.049979, math.pi - 0.05), tol=1e-6)


def test_first_measurement_is_taken_as_it_is_then_blended():
    f = StationPoseFilter(PoseFilterConfig(coef=0.25, timeout=1.0), CAMERA_X)
    assert f.pose is None and f.robot_in_station(Pose2D(0.0, 0.0, 0.0)) is None
    f.update(0.0, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))  # station at (1.04, 0)
    pose_approx(f.pose, (1.04, 0.0, math.pi))
    # the same robot pose, the tag seen 0.2 m farther: measurement at (1.24, 0)
    f.update(0.1, DistanceAngle(1.2, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    # 0.75 * 1.04 + 0.25 * 1.24 = 1.09
    pose_approx(f.pose, (1.09, 0.0, math.pi))
    assert f.count == 2 and f.age(0.4) == pytest.approx(0.3, abs=TOL)


def test_orientation_is_blended_on_the_circle_across_pi():
    # the station's yaw in odom is wrap(-(pi + epsilon)) = pi - epsilon for a robot at the
    # origin: pi - 0.04 for epsilon = 0.04, -pi + 0.04 for epsilon = -0.04. They differ by
    # 0.08 rad across pi: the slerp with coef 0.5 gives pi exactly; an arithmetic mean of the
    # two numbers would give 0, the opposite direction.
    f = StationPoseFilter(PoseFilterConfig(coef=0.5, timeout=1.0), 0.0)
    f.update(0.0, DistanceAngle(1.0, 0.0, 0.04), Pose2D(0.0, 0.0, 0.0))
    assert f.pose.yaw == pytest.approx(math.pi - 0.04, abs=TOL)
    f.update(0.1, DistanceAngle(1.0, 0.0, -0.04), Pose2D(0.0, 0.0, 0.0))
    assert math.cos(f.pose.yaw - math.pi) == pytest.approx(1.0, abs=TOL)


def test_a_gap_longer_than_the_timeout_restarts_the_estimate():
    f = StationPoseFilter(PoseFilterConfig(coef=0.25, timeout=1.0), CAMERA_X)
    f.update(0.0, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    f.update(1.5, DistanceAngle(2.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))  # 1.5 s > 1.0 s
    pose_approx(f.pose, (2.04, 0.0, math.pi))
    assert f.count == 1


def test_the_estimate_stays_in_odom_while_the_robot_moves_blind():
    # seen once from the odom origin: station at (1.04, 0); then the robot drives 0.5 m and
    # turns 0.1 rad without a measurement: base_link in the station frame follows odometry
    f = StationPoseFilter(PoseFilterConfig(coef=0.3, timeout=2.0), CAMERA_X)
    f.update(0.0, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    r = f.robot_in_station(Pose2D(0.5, 0.0, 0.1))
    # station frame: x back towards the robot's start, so odom x 0.5 is station x 1.04 - 0.5
    pose_approx(r, (0.54, 0.0, math.pi + 0.1))


def test_the_measurement_is_mapped_with_the_pose_at_its_stamp():
    # the robot has moved on (odom x 0.3 now), but the frame was taken at odom x 0.1 with d = 1:
    # the station is at 1.14 in odom whatever the pose now
    f = StationPoseFilter(PoseFilterConfig(), CAMERA_X)
    f.update(1.0, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.1, 0.0, 0.0))
    pose_approx(f.pose, (1.14, 0.0, math.pi))
    pose_approx(f.robot_in_station(Pose2D(0.3, 0.0, 0.0)), (0.84, 0.0, math.pi))


@pytest.mark.parametrize("stamp, da, odom", [
    (float("nan"), DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0)),
    (0.2, DistanceAngle(float("inf"), 0.0, 0.0), Pose2D(0.0, 0.0, 0.0)),
    (0.2, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, float("nan"), 0.0)),
    (0.2, DistanceAngle(-1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0)),
    (0.05, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0)),  # older than the last
])
def test_bad_measurements_are_refused_and_change_nothing(stamp, da, odom):
    f = StationPoseFilter(PoseFilterConfig(), CAMERA_X)
    f.update(0.1, DistanceAngle(1.0, 0.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    before = (f.pose, f.stamp, f.count)
    with pytest.raises(ValueError):
        f.update(stamp, da, odom)
    assert (f.pose, f.stamp, f.count) == before


@pytest.mark.parametrize("kwargs", [dict(coef=0.0), dict(coef=1.5), dict(timeout=0.0)])
def test_bad_config_is_refused(kwargs):
    with pytest.raises(ConfigError):
        PoseFilterConfig(**kwargs)

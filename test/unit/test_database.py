"""The dock database: parsing, validation and the pad geometry by hand."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.docking.database import parse_docks
from autocharge.robot_model import RobotModel

TOL = 1e-12  # [m]


# a robot whose camera is 0.04 m ahead of base_link and its receiver 0.05 m behind it
ROBOT = RobotModel(wheel_radius=0.03, wheel_separation=0.1, wheel_width=0.02,
                   camera=(0.04, 0.0, 0.09), receiver=(-0.05, 0.0, -0.02), axle_height=0.03,
                   chassis=(-0.1, 0.05, -0.05, 0.05))


def test_pad_centre_by_hand():
    # the receiver 0.04 + 0.05 = 0.09 m behind the camera, the camera 0.25 m from the tag
    docks = parse_docks({"docks": {"a": {"x": -0.04, "y": 0.5, "yaw": math.pi,
                                         "distance_min": 0.25}}}, robot=ROBOT)
    a = docks["a"]
    assert a.pad_centre() == pytest.approx((0.34, 0.0), abs=TOL)
    # station x points along world -x: the pad is 0.34 m in front of the face, towards -x
    assert a.pad_in_world() == pytest.approx((-0.38, 0.5), abs=TOL)
    assert a.frame == "a"


@pytest.mark.parametrize("bad, why", [
    ({"docks": {}}, "at least one dock"),
    ({"docks": {"a": {"tag_idd": 1}}}, "unknown keys"),
    ({"docks": {"a": {"tag_id": 0}, "b": {"tag_id": 0}}}, "same tag"),
    ({"docks": {"a": {"staging_distance": 0.2}}}, "staging_distance"),
    ({"docks": {"a b": {}}}, "frame name"),
    ({"docks": {"a": {"receiver_x": 0.09}}}, "robot URDF's charging_link"),  # the robot's
])
def test_bad_databases_are_refused(bad, why):
    with pytest.raises(ConfigError, match=why):
        parse_docks(bad)

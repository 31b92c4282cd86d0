"""The dock database: parsing, validation and the pad geometry by hand."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.docks import parse_docks

TOL = 1e-12  # [m]


def test_pad_centre_by_hand():
    docks = parse_docks({"docks": {"a": {"x": -0.04, "y": 0.5, "yaw": math.pi,
                                         "distance_min": 0.25, "receiver_x": 0.09}}})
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
])
def test_bad_databases_are_refused(bad, why):
    with pytest.raises(ConfigError, match=why):
        parse_docks(bad)

"""autocharge.sim.charger.Charger: the receiver on the pads and the battery, without a master.
Hand-computed: a dock at the origin facing +x (yaw 0), distance_min 0.25 m, receiver_x 0.10 m:
its pad's centre at (0.35, 0) m; facing the tag squarely is yaw pi."""
import math

import numpy as np
import pytest

from autocharge import geometry
from autocharge.docking.database import Dock
from autocharge.sim.charger import BatteryConfig, Charger, ChargingConfig, receiver_motion

EXACT = 1e-12  # [-] arithmetic only


def dock(dock_id="a", y=0.0):
    return Dock(id=dock_id, x=0.0, y=y, yaw=0.0, distance_min=0.25, receiver_x=0.10)


def make():
    return Charger(ChargingConfig(tolerance=0.02, heading_tolerance=math.radians(5.0),
                                  stop_speed=0.005, stop_turn_rate=0.02),
                   BatteryConfig(initial=0.5, charge_rate=0.01, discharge_rate=0.001))


def pose(x, y, yaw):
    return geometry.planar_transform(x, y, yaw)


STILL = (np.zeros(3), np.zeros(3))


def test_receiver_speed_has_the_turns_lever_arm():
    # receiver 0.1 m ahead of base_link (x axis), turning at 0.5 rad/s, base standing:
    # the receiver moves at 0.1 * 0.5 = 0.05 m/s
    base, receiver = pose(0.0, 0.0, 0.0), pose(0.1, 0.0, 0.0)
    speed, yaw = receiver_motion(receiver, base, np.zeros(3), np.array([0.0, 0.0, 0.5]))
    assert speed == pytest.approx(0.05, abs=EXACT)
    assert yaw == pytest.approx(0.0, abs=EXACT)


def test_charges_on_the_pad_standing_still_and_steps_the_battery():
    c = make()
    on_pad = pose(0.35 + 0.01, 0.0, math.pi)  # 10 mm off the centre: within 20 mm
    s = c.update(0.0, [dock()], on_pad, on_pad, *STILL)
    assert (s.dock, s.charging, s.changed) == ("a", True, True)
    s = c.update(10.0, [dock()], on_pad, on_pad, *STILL)
    assert (s.dock, s.changed) == ("a", False)
    # 10 s at 0.01 /s: 0.5 + 0.1
    assert c.battery.level == pytest.approx(0.6, abs=EXACT)
    assert c.battery.charging


def test_off_the_pad_too_fast_or_askew_does_not_charge():
    c = make()
    off = pose(0.35 + 0.03, 0.0, math.pi)  # 30 mm off: beyond 20 mm
    assert c.update(0.0, [dock()], off, off, *STILL).dock is None
    on = pose(0.35, 0.0, math.pi)
    moving = (np.array([0.01, 0.0, 0.0]), np.zeros(3))  # 10 mm/s > 5 mm/s
    assert c.update(1.0, [dock()], on, on, *moving).dock is None
    turning = (np.zeros(3), np.array([0.0, 0.0, 0.03]))  # 0.03 rad/s > 0.02 rad/s
    assert c.update(2.0, [dock()], on, on, *turning).dock is None
    askew = pose(0.35, 0.0, math.pi + math.radians(6.0))  # 6 deg > 5 deg
    assert c.update(3.0, [dock()], askew, askew, *STILL).dock is None
    # 3 s off the pads at 0.001 /s
    assert c.battery.level == pytest.approx(0.5 - 0.003, abs=EXACT)


def test_the_dock_whose_pad_it_is_and_reset():
    c = make()
    docks = [dock("a"), dock("b", y=1.0)]
    on_b = pose(0.35, 1.0, math.pi)
    s = c.update(0.0, docks, on_b, on_b, *STILL)
    assert (s.dock, s.changed) == ("b", True)
    c.update(5.0, docks, on_b, on_b, *STILL)
    c.reset()
    assert c.battery.level == 0.5
    assert c.dock == "b"  # judged again at the next update, not forgotten

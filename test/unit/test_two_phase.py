"""The two-phase docking controller (thesis 3.2, 4.2.2): each case of figures 4.8, 4.13, 4.14
against values computed by hand from the default parameters."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.docking.two_phase import (DOCKED, PHASE1, PHASE2, TAG_LOST, WAITING, DockingConfig,
                                DockingController)

TOL = 1e-9  # [-] exact arithmetic, only rounding

CFG = DockingConfig(distance_min=0.25, distance_max=3.0, v_min=0.03, v_max=0.15, phi_min=0.10,
                    phi_max=0.45, phi_ang=0.5, twist_max=0.5, max_angle=0.03,
                    orientation_tolerance=0.02, max_twist2=0.3, tag_timeout=1.0)


def ctrl():
    return DockingController(CFG)


def test_speeds_follow_the_thesis_lines():
    c = ctrl()
    # d = 1.5 m: r = 0.5, V_lin = 0.03 + 0.12 * 0.5 = 0.09 m/s
    assert c.linear_speed(1.5) == pytest.approx(0.09, abs=TOL)
    assert c.linear_speed(0.0) == pytest.approx(0.03, abs=TOL)
    # beyond d_max the ratio saturates at 1: V_max
    assert c.linear_speed(4.5) == pytest.approx(0.15, abs=TOL)


def test_desired_orientation_sign_follows_the_side():
    c = ctrl()
    # d = 1.5, theta = +0.2: 0.10 + 0.35 * 0.5 + 0.5 * 0.2 = 0.375 rad, robot on the right
    assert c.desired_orientation(1.5, 0.2) == pytest.approx(0.375, abs=TOL)
    # mirrored position: same magnitude, other sign
    assert c.desired_orientation(1.5, -0.2) == pytest.approx(-0.375, abs=TOL)


@pytest.mark.parametrize("angle, orientation, expected_sign, case", [
    # figure 4.8 / 4.13, robot on the right of the line (theta > 0), Phi = +0.375 rad:
    (0.2, 0.10, +1, "right, orientation below Phi: counterclockwise towards Phi"),
    (0.2, 0.50, -1, "right, orientation above Phi: clockwise back"),
    (0.2, -0.30, +1, "right, turned the wrong way: counterclockwise"),
    # robot on the left (theta < 0), Phi = -0.375 rad:
    (-0.2, -0.10, -1, "left, |orientation| below |Phi|: clockwise towards Phi"),
    (-0.2, -0.50, +1, "left, |orientation| above |Phi|: counterclockwise back"),
    (-0.2, 0.30, -1, "left, turned the wrong way: clockwise"),
])
def test_phase1_cases(angle, orientation, expected_sign, case):
    cmd = ctrl().update(1.5, angle, orientation, t=0.0)
    assert cmd.phase == PHASE1, case
    # V_ang = +-twist_max * r = +-0.5 * 0.5
    assert cmd.angular == pytest.approx(expected_sign * 0.25, abs=TOL), case
    assert cmd.linear == pytest.approx(0.09, abs=TOL), case
    assert cmd.desired_orientation == pytest.approx(math.copysign(0.375, angle), abs=TOL), case


@pytest.mark.parametrize("orientation, expected", [
    (0.05, -0.3 * 0.5),   # turned counterclockwise beyond tolerance: clockwise back
    (-0.05, +0.3 * 0.5),  # turned clockwise beyond tolerance: counterclockwise back
    (0.01, 0.0),          # within tolerance: straight
    (-0.019, 0.0),
])
def test_phase2_keeps_orientation_within_tolerance(orientation, expected):
    cmd = ctrl().update(1.5, 0.02, orientation, t=0.0)
    assert cmd.phase == PHASE2
    assert cmd.angular == pytest.approx(expected, abs=TOL)
    assert cmd.linear == pytest.approx(0.09, abs=TOL)
    assert math.isnan(cmd.desired_orientation)


def test_phase_boundary_is_max_angle_on_both_sides():
    c = ctrl()
    assert c.update(1.0, 0.0301, 0.0, 0.0).phase == PHASE1
    assert c.update(1.0, 0.0299, 0.0, 0.1).phase == PHASE2
    assert c.update(1.0, -0.0301, 0.0, 0.2).phase == PHASE1
    assert c.update(1.0, -0.03, 0.0, 0.3).phase == PHASE2


def test_stops_below_d_min_and_stays_docked():
    c = ctrl()
    cmd = c.update(0.249, 0.2, 0.3, 0.0)
    assert (cmd.phase, cmd.linear, cmd.angular) == (DOCKED, 0.0, 0.0)
    # noise pushes the measured distance back above d_min: still docked, still stopped
    cmd = c.update(0.26, 0.0, 0.0, 0.1)
    assert (cmd.phase, cmd.linear, cmd.angular) == (DOCKED, 0.0, 0.0)
    c.reset()
    assert c.update(0.26, 0.0, 0.0, 0.2).phase == PHASE2


def test_tag_timeout_stops_and_recovers():
    c = ctrl()
    assert c.check_timeout(0.0).phase == WAITING
    c.update(2.0, 0.1, 0.0, t=10.0)
    assert c.check_timeout(10.9) is None
    cmd = c.check_timeout(11.01)
    assert (cmd.phase, cmd.linear, cmd.angular) == (TAG_LOST, 0.0, 0.0)
    assert c.update(2.0, 0.1, 0.0, t=11.5).phase == PHASE1


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_is_rejected(bad):
    c = ctrl()
    with pytest.raises(ValueError):
        c.update(bad, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError):
        c.update(1.0, bad, 0.0, 0.0)
    with pytest.raises(ValueError):
        c.update(1.0, 0.0, bad, 0.0)
    assert c.last_input_time is None  # a rejected input does not count as seeing the tag


def test_bad_parameters_are_named():
    with pytest.raises(ConfigError, match="distance_max"):
        DockingConfig(distance_min=1.0, distance_max=0.5)
    with pytest.raises(ConfigError, match="v_max"):
        DockingConfig(v_min=0.2, v_max=0.1)
    with pytest.raises(ConfigError, match="max_angle"):
        DockingConfig(max_angle=float("nan"))

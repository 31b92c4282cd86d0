"""Wheel odometry (thesis 5.4.2) against arcs computed by hand: straight line, turn in place,
a quarter circle of known radius; the actual interval between messages; bad input; the
covariance model; the YAML defaults."""
import math
import pathlib

import numpy as np
import pytest
import yaml

from autocharge.config import ConfigError
from autocharge.base.odometry import (SPEED_FIRST, SPEED_GAP, SPEED_OK, SPEED_TIME_JUMP, Odometry,
                                 OdometryConfig, OdometryInputError)
from autocharge.robot_model import package_robot

POSITION_TOL = 1e-6  # [m] the arc integration is exact: only rounding
ANGLE_TOL = 1e-9     # [rad]
SPEED_TOL = 1e-9     # [m/s], [rad/s]
VAR_REL = 1e-9       # [-] relative, covariance entries

# The thesis's robot counting one edge per slot: 20 ticks/rev, r = 0.0325 m, b = 0.14 m.
CFG = OdometryConfig(ticks_per_revolution=20, wheel_radius=0.0325, wheel_separation=0.14,
                     max_interval=0.5, max_ticks=100, slip_variance=0.001)
M_PER_TICK = 2 * math.pi * 0.0325 / 20   # 0.010210176 m of wheel travel per tick
RAD_PER_TICK = 2 * math.pi / 20          # 0.314159 rad of wheel turn per tick
REPO = pathlib.Path(__file__).resolve().parents[2]


def feed(odo, messages):
    """messages: (left, right, t); returns the list of states."""
    return [odo.update(l, r, t) for l, r, t in messages]


def test_straight_line():
    odo = Odometry(CFG)
    first = odo.update(0, 0, 0.0)
    assert first.speed_status == SPEED_FIRST and first.v is None
    states = feed(odo, [(5, 5, 0.1 * (i + 1)) for i in range(20)])
    # 100 ticks per wheel: 5 turns of 0.2042 m = 1.0210176 m along x
    assert odo.x == pytest.approx(100 * M_PER_TICK, abs=POSITION_TOL)
    assert odo.x == pytest.approx(1.0210176, abs=POSITION_TOL)
    assert odo.y == pytest.approx(0.0, abs=POSITION_TOL)
    assert odo.yaw == pytest.approx(0.0, abs=ANGLE_TOL)
    last = states[-1]
    assert last.speed_status == SPEED_OK
    # 5 ticks in 0.1 s: 5 * 0.314159 / 0.1 = 15.70796 rad/s each wheel, v = 0.510509 m/s
    assert last.wl == pytest.approx(15.7079633, abs=1e-6)
    assert last.wr == pytest.approx(15.7079633, abs=1e-6)
    assert last.v == pytest.approx(0.5105088, abs=1e-6)
    assert last.w == pytest.approx(0.0, abs=SPEED_TOL)


def test_straight_line_along_the_heading():
    odo = Odometry(CFG)
    odo.reset(1.0, 2.0, math.radians(150))
    feed(odo, [(0, 0, 0.0), (-10, -10, 0.1)])  # backwards 10 ticks = 0.10210176 m
    d = -10 * M_PER_TICK
    assert odo.x == pytest.approx(1.0 + d * math.cos(math.radians(150)), abs=POSITION_TOL)
    assert odo.y == pytest.approx(2.0 + d * math.sin(math.radians(150)), abs=POSITION_TOL)
    assert odo.yaw == pytest.approx(math.radians(150), abs=ANGLE_TOL)


def test_turn_in_place():
    odo = Odometry(CFG)
    states = feed(odo, [(0, 0, 0.0)] + [(-2, 2, 0.1 * (i + 1)) for i in range(10)])
    # each wheel 20 ticks = 0.2042035 m, opposite: yaw = 2 * 0.2042035 / 0.14 = 2.9171931 rad
    assert odo.yaw == pytest.approx(2.9171931, abs=1e-6)
    assert odo.x == pytest.approx(0.0, abs=POSITION_TOL)
    assert odo.y == pytest.approx(0.0, abs=POSITION_TOL)
    # w = (wr - wl) r / b: 4 ticks * 0.0102102 m / 0.14 m / 0.1 s = 2.9171931 rad/s, v = 0
    assert states[-1].w == pytest.approx(2.9171931, abs=1e-6)
    assert states[-1].v == pytest.approx(0.0, abs=SPEED_TOL)
    # two more steps: 3.5006317 rad, wrapped into [-pi, pi): 3.5006317 - 2 pi = -2.7825536
    feed(odo, [(-2, 2, 1.1), (-2, 2, 1.2)])
    assert odo.yaw == pytest.approx(-2.7825536, abs=1e-6)


def quarter_circle_config():
    # 1 cm of wheel travel per tick (r = 0.1/pi m) and b = 0.44/pi m: 11 steps of (3, 5)
    # ticks each turn by 0.02 m / b = pi/22 rad, a quarter circle in all, of radius
    # R = b/2 * (5 + 3) / (5 - 3) = 2 b = 0.880/pi = 0.2801127 m about (0, R).
    return OdometryConfig(ticks_per_revolution=20, wheel_radius=0.1 / math.pi,
                          wheel_separation=0.44 / math.pi)


def test_quarter_circle_of_known_radius():
    odo = Odometry(quarter_circle_config())
    radius = 0.88 / math.pi
    odo.update(0, 0, 0.0)
    for i in range(11):
        odo.update(3, 5, 0.1 * (i + 1))
        th = (i + 1) * math.pi / 22
        # every step ends on the circle
        assert odo.x == pytest.approx(radius * math.sin(th), abs=POSITION_TOL)
        assert odo.y == pytest.approx(radius * (1 - math.cos(th)), abs=POSITION_TOL)
    assert odo.x == pytest.approx(0.2801127, abs=POSITION_TOL)
    assert odo.y == pytest.approx(0.2801127, abs=POSITION_TOL)
    assert odo.yaw == pytest.approx(math.pi / 2, abs=ANGLE_TOL)


def test_thesis_euler_step_would_miss_the_quarter_circle():
    # Shows the tolerance above discriminates: the thesis's rule (move along the old heading,
    # then turn) ends about 2.8 cm off the same circle.
    x = y = th = 0.0
    for _ in range(11):
        x += 0.04 * math.cos(th)
        y += 0.04 * math.sin(th)
        th += math.pi / 22
    radius = 0.88 / math.pi
    assert math.hypot(x - radius, y - radius) > 100 * POSITION_TOL


def test_speed_uses_the_actual_interval():
    odo = Odometry(CFG)
    times = [0.0, 0.05, 0.20, 0.27, 0.40]
    states = feed(odo, [(0, 0, times[0])] + [(2, 2, t) for t in times[1:]])
    # 2 ticks = 0.0204204 m each wheel over 0.05, 0.15, 0.07, 0.13 s
    for state, dt, v in zip(states[1:], (0.05, 0.15, 0.07, 0.13),
                            (0.4084070, 0.1361357, 0.2917193, 0.1570796)):
        assert state.speed_status == SPEED_OK
        assert state.interval == pytest.approx(dt, abs=1e-12)
        assert state.v == pytest.approx(v, abs=1e-6)
        assert state.wl == pytest.approx(2 * RAD_PER_TICK / dt, abs=1e-6)
    # the pose counts ticks, whatever the intervals: 8 ticks
    assert odo.x == pytest.approx(8 * M_PER_TICK, abs=POSITION_TOL)


def test_speed_over_the_device_period_ignores_arrival_jitter():
    # tick_period 0.1 s: the firmware counted each message's ticks over 0.1 s, so messages
    # bunched by the host (0.098 s, then 0.002 s apart) still give 2 ticks / 0.1 s each,
    # not 2 ticks / 0.002 s = 314 rad/s.
    odo = Odometry(OdometryConfig(ticks_per_revolution=20, tick_period=0.1))
    states = feed(odo, [(0, 0, 0.0), (2, 2, 0.098), (2, 2, 0.100), (2, 2, 0.25)])
    for state in states[1:]:
        assert state.speed_status == SPEED_OK
        assert state.wl == pytest.approx(2 * RAD_PER_TICK / 0.1, abs=SPEED_TOL)
        assert state.v == pytest.approx(2 * M_PER_TICK / 0.1, abs=SPEED_TOL)
        # quantisation variance over the counting period: (2 pi / 20)^2 / (6 * 0.1^2)
        assert state.wheel_speed_variance == pytest.approx(RAD_PER_TICK ** 2 / 0.06,
                                                           rel=VAR_REL)
    gap = odo.update(1, 1, 1.0)  # a gap still gives no speed
    assert gap.speed_status == SPEED_GAP and gap.v is None
    with pytest.raises(ConfigError):
        OdometryConfig(tick_period=-0.1)


def test_gap_moves_the_pose_but_gives_no_speed():
    odo = Odometry(CFG)
    feed(odo, [(0, 0, 0.0), (2, 2, 0.1)])
    gap = odo.update(3, 3, 1.0)  # 0.9 s > max_interval
    assert gap.speed_status == SPEED_GAP
    assert gap.interval == pytest.approx(0.9)
    assert gap.v is None and gap.wl is None and gap.wheel_speed_variance is None
    assert odo.x == pytest.approx(5 * M_PER_TICK, abs=POSITION_TOL)
    after = odo.update(1, 1, 1.1)  # the interval restarted at 1.0
    assert after.speed_status == SPEED_OK
    assert after.v == pytest.approx(M_PER_TICK / 0.1, abs=1e-6)


def test_time_going_back_gives_no_speed():
    odo = Odometry(CFG)
    feed(odo, [(0, 0, 10.0), (1, 1, 10.1)])
    back = odo.update(1, 1, 5.0)
    assert back.speed_status == SPEED_TIME_JUMP and back.v is None
    assert odo.x == pytest.approx(2 * M_PER_TICK, abs=POSITION_TOL)
    assert odo.update(1, 1, 5.1).v == pytest.approx(M_PER_TICK / 0.1, abs=1e-6)


@pytest.mark.parametrize("left, right", [
    (float("nan"), 1.0), (1.0, float("inf")), (-float("inf"), 0.0),
    (101.0, 0.0), (0.0, -250.0),   # beyond max_ticks = 100 in one message
])
def test_bad_ticks_are_rejected_and_restart_the_interval(left, right):
    odo = Odometry(CFG)
    feed(odo, [(0, 0, 0.0), (2, 2, 0.1)])
    before = (odo.x, odo.y, odo.yaw, odo.covariance.copy())
    with pytest.raises(OdometryInputError):
        odo.update(left, right, 0.2)
    assert (odo.x, odo.y, odo.yaw) == before[:3]
    assert np.array_equal(odo.covariance, before[3])
    # the rejected message's ticks are lost: the next speed is over 0.3 - 0.2, not 0.3 - 0.1
    state = odo.update(2, 2, 0.3)
    assert state.interval == pytest.approx(0.1)
    assert state.v == pytest.approx(2 * M_PER_TICK / 0.1, abs=1e-6)


def test_largest_accepted_count():
    odo = Odometry(CFG)
    odo.update(100, -100, 0.0)  # = max_ticks: accepted
    assert odo.yaw != 0.0


def test_time_must_be_finite():
    with pytest.raises(ValueError):
        Odometry(CFG).update(0, 0, float("nan"))


def test_covariance_of_one_straight_step():
    k, b = 0.001, 0.14
    odo = Odometry(CFG)
    odo.update(0, 0, 0.0)
    assert np.array_equal(odo.covariance, np.zeros((3, 3)))  # standing: no growth
    state = odo.update(5, 5, 0.1)
    s = 5 * M_PER_TICK
    # Fw columns at yaw 0 for ds_r, ds_l: [1/2, s/(2b), 1/b], [1/2, -s/(2b), -1/b], each
    # with variance k s: var x = k s / 2, var y = k s^3 / (2 b^2), var yaw = 2 k s / b^2,
    # cov(y, yaw) = k s^2 / b^2, the others 0.
    expected = np.array([[k * s / 2, 0.0, 0.0],
                         [0.0, k * s ** 3 / (2 * b ** 2), k * s ** 2 / b ** 2],
                         [0.0, k * s ** 2 / b ** 2, 2 * k * s / b ** 2]])
    assert np.allclose(state.pose_covariance, expected, rtol=VAR_REL, atol=1e-15)
    # wheel speed variance from tick quantisation: (2 pi / 20)^2 / (6 * 0.1^2)
    assert state.wheel_speed_variance == pytest.approx(1.6449341, rel=1e-6)
    assert state.v_variance == pytest.approx(0.0325 ** 2 * 1.6449341 / 2, rel=1e-6)
    assert state.w_variance == pytest.approx(2 * 0.0325 ** 2 * 1.6449341 / b ** 2, rel=1e-6)


def test_covariance_stays_symmetric_and_grows():
    odo = Odometry(CFG)
    odo.update(0, 0, 0.0)
    prev_trace = 0.0
    for i, (l, r) in enumerate([(3, 5), (5, 5), (-2, 2), (4, 1), (-3, -3)] * 10):
        odo.update(l, r, 0.1 * (i + 1))
        p = odo.covariance
        assert np.allclose(p, p.T, atol=1e-15)
        assert np.min(np.linalg.eigvalsh(p)) > -1e-12
        assert np.trace(p) > prev_trace
        prev_trace = np.trace(p)


@pytest.mark.parametrize("field, value", [
    ("ticks_per_revolution", 0), ("wheel_radius", -0.03), ("wheel_separation", 0.0),
    ("max_interval", 0.0), ("max_ticks", float("nan")), ("slip_variance", -1e-3),
])
def test_bad_config_is_refused(field, value):
    with pytest.raises(ConfigError):
        OdometryConfig(**{field: value})


def test_yaml_defaults_match_the_node_config():
    from autocharge.ros.odometry_node import OdometryNodeConfig
    values = {}
    for name in ("robot.yaml", "odometry.yaml"):
        values.update(yaml.safe_load((REPO / "config" / name).read_text()))
    assert "wheel_radius" not in values and "wheel_separation" not in values  # the URDF's
    robot = package_robot()
    values.update(wheel_radius=robot.wheel_radius, wheel_separation=robot.wheel_separation)
    default = OdometryNodeConfig()
    assert sorted(values) == sorted(f for f in vars(default))  # every parameter documented
    for key, value in values.items():
        assert getattr(default, key) == value, key
    assert default.ticks_per_revolution == 40  # the firmware counts both edges of 20 slots
    with pytest.raises(ConfigError):
        OdometryNodeConfig(odom_frame="")

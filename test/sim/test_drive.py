"""Differential drive in pybullet against hand-computed motion (thesis 5.1, kinematics)."""
import math

import pytest

from autocharge import geometry as g
from sim_helpers import run

POSITION_TOL = 0.005  # [m] over a 4 s arc (up to 0.8 m of travel)
YAW_TOL = 0.005       # [rad] over the same arc
SPEED_TOL = 0.005     # [m/s] / [rad/s] steady-state twist
RAMP_TOL = 0.003      # [m] distance lost to the acceleration ramp
ODOM_TOL = 0.005      # [m] / [rad] encoder odometry against ground truth after 4 s
SETTLE = 1.0          # [s] past the acceleration ramp (0.235 s at 1 m/s^2 here)
T = 4.0               # [s] length of the measured arc


def planar(world):
    """(x [m], y [m], yaw [rad]) of base_link in world."""
    t = world.base_pose()
    return t[0, 3], t[1, 3], g.yaw_from_quaternion(g.matrix_to_quaternion(t[:3, :3]))


@pytest.mark.parametrize("v, w", [(0.2, 0.0), (0.2, 0.5), (0.0, 1.0), (-0.1, -0.3), (0.15, -0.4)])
def test_constant_command_drives_the_arc(make_world, v, w):
    world = make_world(start_x=-2.5, start_y=0.3, start_yaw=0.4, cmd_timeout=100.0)
    world.set_command(v, w)
    run(world, SETTLE)  # the start-up ramp is not part of the arc
    x0, y0, yaw0 = planar(world)
    run(world, T)
    x1, y1, yaw1 = planar(world)
    # by hand, in the frame of the pose at SETTLE: arc of radius v / w, or a straight line
    th = w * T
    if abs(w) > 1e-9:
        fwd, left = (v / w) * math.sin(th), (v / w) * (1.0 - math.cos(th))
    else:
        fwd, left = v * T, 0.0
    ex = x0 + fwd * math.cos(yaw0) - left * math.sin(yaw0)
    ey = y0 + fwd * math.sin(yaw0) + left * math.cos(yaw0)
    assert math.hypot(x1 - ex, y1 - ey) < POSITION_TOL
    assert abs(g.angle_diff(yaw1, yaw0 + th)) < YAW_TOL
    lin, ang = world.base_twist()
    assert lin[0] == pytest.approx(v, abs=SPEED_TOL)
    assert lin[1] == pytest.approx(0.0, abs=SPEED_TOL)  # no side slip
    assert ang[2] == pytest.approx(w, abs=SPEED_TOL)


def test_wheels_turn_forward_for_positive_speed(make_world):
    world = make_world(cmd_timeout=100.0)
    world.set_command(0.1, 0.0)
    run(world, 1.0)
    _, (wl, wr) = world.wheel_states()
    expected = 0.1 / (world.cfg.wheel_diameter / 2.0)  # [rad/s]
    assert wl == pytest.approx(expected, rel=0.02) and wr == pytest.approx(expected, rel=0.02)
    assert planar(world)[0] > world.cfg.start_x + 0.05


def test_acceleration_limit_ramps_the_speed(make_world):
    a, v = 0.5, 0.2  # [m/s^2], [m/s]: the ramp lasts v / a = 0.4 s
    world = make_world(wheel_acceleration=a, cmd_timeout=100.0)
    world.set_command(v, 0.0)
    run(world, 0.2)
    assert world.base_twist()[0][0] == pytest.approx(a * 0.2, abs=SPEED_TOL)
    run(world, 0.8)
    # after 1 s: v * 1 s less the ramp's loss v^2 / (2 a) = 0.04 m
    assert planar(world)[0] - world.cfg.start_x == pytest.approx(v * 1.0 - v * v / (2 * a),
                                                                 abs=RAMP_TOL)


def test_cmd_timeout_stops_the_robot(make_world):
    a, v, timeout = 1.0, 0.2, 0.5
    world = make_world(wheel_acceleration=a, cmd_timeout=timeout)
    world.set_command(v, 0.0)
    run(world, 0.45)
    assert world.command_active()
    run(world, 1.55)
    assert not world.command_active()
    lin, ang = world.base_twist()
    assert abs(lin[0]) < 1e-3 and abs(ang[2]) < 1e-3
    # ramp up and ramp down lose and gain the same v^2 / (2 a): distance = v * timeout
    assert planar(world)[0] - world.cfg.start_x == pytest.approx(v * timeout, abs=RAMP_TOL)


def test_nan_command_is_rejected_and_the_last_one_kept(make_world):
    world = make_world(cmd_timeout=100.0)
    world.set_command(0.1, 0.0)
    for bad in ((float("nan"), 0.0), (0.1, float("inf"))):
        with pytest.raises(ValueError):
            world.set_command(*bad)
    run(world, 1.0)
    assert world.base_twist()[0][0] == pytest.approx(0.1, abs=SPEED_TOL)


def test_robot_at_rest_stays_put(make_world):
    world = make_world(start_x=-2.0, start_y=0.5, start_yaw=-0.2)
    x0, y0, yaw0 = planar(world)
    assert (x0, y0, yaw0) == pytest.approx((-2.0, 0.5, -0.2), abs=1e-6)
    assert world.base_pose()[2, 3] == pytest.approx(world.cfg.wheel_diameter / 2, abs=1e-3)
    run(world, 5.0)
    x1, y1, yaw1 = planar(world)
    assert math.hypot(x1 - x0, y1 - y0) < 0.001 and abs(yaw1 - yaw0) < 0.001


def test_encoder_odometry_follows_the_ground_truth(make_world):
    world = make_world(start_x=-2.5, start_y=-0.4, start_yaw=0.3, cmd_timeout=100.0)
    world.set_command(0.15, 0.3)
    run(world, 2.0)
    world.set_command(0.1, -0.5)
    run(world, 2.0)
    # odometry starts at zero: express the truth relative to the start pose
    x, y, yaw = planar(world)
    rel = g.invert(g.planar_transform(-2.5, -0.4, 0.3)) @ g.planar_transform(x, y, yaw)
    o = world.odometry
    assert math.hypot(o.x - rel[0, 3], o.y - rel[1, 3]) < ODOM_TOL
    assert abs(g.angle_diff(o.yaw, yaw - 0.3)) < ODOM_TOL
    assert math.hypot(o.x, o.y) > 0.3  # it did move

"""The world's reset and teleport (Gazebo's reset_world, set_model_state): the robot where it
was put, at rest, the command dropped; the start state again after a reset; and it drives on
from there as from a fresh start."""
import math

import numpy as np
import pytest

from autocharge import geometry
from sim_helpers import run

START = dict(start_x=-2.0, start_y=0.3, start_yaw=0.4)


def planar(world):
    t = world.base_pose()
    return t[0, 3], t[1, 3], math.atan2(t[1, 0], t[0, 0]), t[2, 3]


def test_teleport_puts_the_robot_there_at_rest(make_world):
    world = make_world(**START)
    world.set_command(0.2, 0.5)
    run(world, 1.0)
    angles = world.wheel_states()[0]
    world.teleport(-1.2, -0.4, -2.5)
    x, y, yaw, z = planar(world)
    assert (x, y, yaw) == pytest.approx((-1.2, -0.4, -2.5), abs=1e-9)
    assert z == pytest.approx(world.radius, abs=1e-9)
    lin, ang = world.base_twist()
    assert np.allclose(lin, 0.0) and np.allclose(ang, 0.0)
    assert world.wheel_states()[0] == pytest.approx(angles, abs=1e-12)  # angles kept
    assert world.wheel_states()[1] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert not world.command_active()
    run(world, 1.0)  # no command: it stays (settling on its wheels: well under a millimetre)
    x2, y2, yaw2, _ = planar(world)
    assert math.hypot(x2 - x, y2 - y) < 1e-3 and abs(geometry.wrap_angle(yaw2 - yaw)) < 1e-3


def test_teleport_refuses_a_non_finite_pose(make_world):
    world = make_world(**START)
    before = planar(world)
    with pytest.raises(ValueError):
        world.teleport(float("nan"), 0.0, 0.0)
    assert planar(world) == pytest.approx(before, abs=1e-12)


def test_reset_is_the_start_state_and_drives_as_a_fresh_world(make_world):
    fresh, used = make_world(**START), make_world(**START)
    start = planar(fresh)
    used.set_command(0.15, -0.3)
    run(used, 2.0)
    used.teleport(-0.5, 0.5, 3.0)
    used.reset()
    assert planar(used) == pytest.approx(start, abs=1e-9)
    assert used.wheel_states() == ((0.0, 0.0), (0.0, 0.0))
    assert (used.odometry.x, used.odometry.y, used.odometry.yaw) == (0.0, 0.0, 0.0)
    # the same drive from both: the same arc (pybullet's contact state differs a little)
    for world in (fresh, used):
        world.set_command(0.1, 0.2)
        run(world, 2.0)
    a, b = planar(fresh), planar(used)
    assert math.hypot(a[0] - b[0], a[1] - b[1]) < 2e-3 and abs(a[2] - b[2]) < 5e-3
    assert used.odometry.x == pytest.approx(fresh.odometry.x, abs=2e-3)


def test_teleport_out_of_contact(make_world):
    """Docked against the station, then carried away: contact ends at once."""
    world = make_world(start_x=-0.2, start_y=0.0, start_yaw=0.0)
    for _ in range(30):  # commands time out: renewed every 0.1 s
        world.set_command(0.1, 0.0)
        run(world, 0.1)
    assert world.in_contact()
    world.teleport(-2.0, 0.0, 0.0)
    assert not world.in_contact()

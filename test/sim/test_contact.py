"""ground truth contact: the robot touching the station or the wall, and the docking geometry."""
import pytest

from sim_helpers import run

FRONT_X = 0.05         # [m] robot front (chassis and camera) ahead of base_link (urdf/robot.urdf)
STATION_FACE_X = -0.04  # [m] world x of the station's front face
CONTACT_TOL = 0.005    # [m] base_link x at the first contact
V = 0.1                # [m/s]


def drive_until_contact(world, limit):
    """Step until the first contact or ``limit`` [s]; returns the sim time [s] of the contact."""
    while world.time < limit:
        world.step()
        if world.in_contact():
            return world.time
    return None


def test_no_contact_while_apart(make_world):
    world = make_world(start_x=-0.5)
    run(world, 0.5)
    assert not world.in_contact()


def test_driving_into_the_station_touches_it_front_first(make_world):
    world = make_world(start_x=-0.3, cmd_timeout=100.0)
    world.set_command(V, 0.0)
    t = drive_until_contact(world, 5.0)
    assert t is not None
    # by hand: the front touches the face when base_link is at -0.04 - 0.05 = -0.09 m
    assert world.base_pose()[0, 3] == pytest.approx(STATION_FACE_X - FRONT_X, abs=CONTACT_TOL)
    run(world, 1.0)  # pushing on: the contact persists and the station does not give way
    assert world.in_contact()
    assert world.base_pose()[0, 3] < STATION_FACE_X - FRONT_X + CONTACT_TOL


def test_driving_into_the_wall_beside_the_station_touches_it(make_world):
    world = make_world(start_x=-0.4, start_y=0.6, cmd_timeout=100.0)
    world.set_command(V, 0.0)
    assert drive_until_contact(world, 6.0) is not None
    # the wall is the plane x = 0: the front stops there
    assert world.base_pose()[0, 3] == pytest.approx(-FRONT_X, abs=CONTACT_TOL)

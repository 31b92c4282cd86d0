"""REP 120's base_footprint: robot.urdf's massless root, which pybullet does not load."""
import numpy as np
import pybullet as p
import pytest

from sim_helpers import run

AXLE_HEIGHT = 0.0325   # [m] base_link above the floor: the wheel radius (urdf/robot.urdf)
ROBOT_MASS = 0.972     # [kg] the URDF's masses added up (pybullet gives a link without one 1 kg)
MASS_TOL = 1e-6        # [kg]
POSE_TOL = 1e-3        # [m] settling on the wheels moves base_link by well under a millimetre


def test_the_robot_weighs_what_its_urdf_says(make_world):
    world = make_world()
    c = world.client
    links = range(-1, p.getNumJoints(world.robot, physicsClientId=c))
    mass = sum(p.getDynamicsInfo(world.robot, i, physicsClientId=c)[0] for i in links)
    assert mass == pytest.approx(ROBOT_MASS, abs=MASS_TOL)


def test_base_footprint_is_base_link_on_the_floor(make_world):
    world = make_world(start_x=-1.0, start_y=0.3, start_yaw=0.4)
    run(world, 0.5)
    base, footprint = world.base_pose(), world.link_pose("base_footprint")
    assert footprint[2, 3] == pytest.approx(0.0, abs=POSE_TOL)
    assert base[2, 3] - footprint[2, 3] == pytest.approx(AXLE_HEIGHT, abs=1e-9)
    assert footprint[:3, :3] == pytest.approx(base[:3, :3], abs=1e-12)
    assert world.frame_in_base("base_footprint") == pytest.approx(
        np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -AXLE_HEIGHT], [0, 0, 0, 1]]), abs=1e-9)


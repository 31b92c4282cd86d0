"""Helpers of the pybullet tests (a plain module: conftest.py is not importable by name)."""
import os

URDF_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "urdf")
ROBOT_URDF = os.path.join(URDF_DIR, "robot.urdf")
STATION_URDF = os.path.join(URDF_DIR, "station.urdf")


def run(world, seconds):
    """Step ``world`` for ``seconds`` [s] of sim time."""
    for _ in range(int(round(seconds / world.dt))):
        world.step()

"""Every URDF passes check_urdf; the robot and station agree on the docking geometry."""
import glob
import math
import os
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from autocharge import geometry as g

URDF_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "urdf")
URDFS = sorted(glob.glob(os.path.join(URDF_DIR, "*.urdf")))
TOL = 1e-9  # [m] / [rad]


def joint(root, name):
    j = root.find("joint[@name='%s']" % name)
    assert j is not None, name
    o = j.find("origin")
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    return j, g.transform(xyz, g.quaternion_from_euler(*rpy))


def test_the_urdfs_are_there():
    names = {os.path.basename(u) for u in URDFS}
    assert {"robot.urdf", "station.urdf"} <= names


@pytest.mark.parametrize("urdf", URDFS, ids=os.path.basename)
def test_check_urdf_passes(urdf):
    out = subprocess.run(["check_urdf", urdf], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Successfully Parsed XML" in out.stdout


def root_link(root):
    children = {j.find("child").get("link") for j in root.iter("joint")}
    roots = [link for link in root.iter("link") if link.get("name") not in children]
    assert len(roots) == 1
    return roots[0]


@pytest.mark.parametrize("urdf", URDFS, ids=os.path.basename)
def test_every_link_but_the_root_has_a_positive_mass(urdf):
    root = ET.parse(urdf).getroot()
    top = root_link(root)
    # KDL (robot_state_publisher) warns of a root link with an inertia: REP 120's footprint
    assert top.find("inertial") is None, top.get("name")
    for link in root.iter("link"):
        if link is not top:
            mass = link.find("inertial/mass")
            assert mass is not None and float(mass.get("value")) > 0, link.get("name")


def test_roots_are_base_footprint_and_station():
    robot = ET.parse(os.path.join(URDF_DIR, "robot.urdf")).getroot()
    station = ET.parse(os.path.join(URDF_DIR, "station.urdf")).getroot()
    assert root_link(robot).get("name") == "base_footprint"
    assert root_link(station).get("name") == "station"
    j, footprint = joint(robot, "base_footprint_joint")
    assert (j.get("type"), j.find("parent").get("link"), j.find("child").get("link")) == \
        ("fixed", "base_footprint", "base_link")
    radius = float(robot.find("link[@name='left_wheel']/visual/geometry/cylinder").get("radius"))
    # base_link at axle height, straight above the footprint
    assert footprint == pytest.approx(g.transform((0, 0, radius), (0, 0, 0, 1)), abs=TOL)


def test_robot_frames():
    root = ET.parse(os.path.join(URDF_DIR, "robot.urdf")).getroot()
    for name in ("left_wheel_joint", "right_wheel_joint"):
        j, _ = joint(root, name)
        assert j.get("type") == "continuous"
        assert [float(v) for v in j.find("axis").get("xyz").split()] == [0, 1, 0]  # + = forward
    _, left = joint(root, "left_wheel_joint")
    _, right = joint(root, "right_wheel_joint")
    assert left[1, 3] - right[1, 3] == pytest.approx(0.14, abs=TOL)  # wheel_separation
    # optical frame: z forward (= camera x), x right (= -y), y down (= -z)
    _, optical = joint(root, "camera_optical_joint")
    assert optical[:3, :3] == pytest.approx(np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]]), abs=TOL)


def test_tag_centre_is_at_the_camera_height_and_faces_out():
    robot = ET.parse(os.path.join(URDF_DIR, "robot.urdf")).getroot()
    station = ET.parse(os.path.join(URDF_DIR, "station.urdf")).getroot()
    _, footprint = joint(robot, "base_footprint_joint")
    _, camera = joint(robot, "camera_joint")
    camera_height = (footprint @ camera)[2, 3]  # above the floor
    _, tag = joint(station, "tag_joint")
    assert tag[2, 3] == pytest.approx(camera_height, abs=TOL)
    assert camera_height == pytest.approx(0.12, abs=TOL)
    # tag z (out of the face) = station x; tag x (viewer's right) = station y; tag y = up
    assert tag[:3, :3] == pytest.approx(np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]), abs=TOL)
    assert math.isclose(tag[0, 3], 0.0, abs_tol=TOL)  # on the station's front face

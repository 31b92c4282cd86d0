"""The robot's and the station's geometry read from their URDFs (xml.etree, no ROS): the one
source of wheel radius and separation, camera mount, charging receiver, tag mount and station
body, as diff_drive_controller reads its wheels from the URDF.

Robot (urdf/robot.urdf, frames in base_link, x forward, y left, z up): the wheel radius is the
radius of the left wheel's collision sphere or cylinder (the right one must agree); the wheel
separation the distance between the two wheel joints' origins along y; the camera mount the
origin of ``camera_link``, the receiver the origin of ``charging_link``, the axle height the
origin of base_link above the root ``base_footprint``.

Station (urdf/station.urdf, frames in its root ``station``: on the floor below the tag centre,
x out of the tag's face, z up): the tag mount is the origin of the ``tag`` link; body and wall
the floor-plane extents of ``station_body``'s and ``wall``'s collision boxes. Where a station stands, which tag it
carries and where its charging pad lies is the dock database's (autocharge.docking.database).

The ROS nodes parse the ``robot_description`` parameter's text (autocharge.ros.params
robot_model()); the core's defaults come from the package's own files (``package_robot()``).
"""
import dataclasses
import functools
import math
import os
import xml.etree.ElementTree as ET
from typing import NamedTuple, Tuple

import numpy as np

from autocharge import geometry
from autocharge.config import ConfigError

LEFT_WHEEL_JOINT, RIGHT_WHEEL_JOINT = "left_wheel_joint", "right_wheel_joint"
CAMERA_LINK, RECEIVER_LINK, BASE_LINK = "camera_link", "charging_link", "base_link"
TAG_LINK, STATION_BODY_LINK, WALL_LINK = "tag", "station_body", "wall"


class RobotModel(NamedTuple):
    """The robot's geometry [m] in base_link."""
    wheel_radius: float                  # [m]
    wheel_separation: float              # [m] wheel joint origins, centre to centre
    wheel_width: float                   # [m] the wheels' visual cylinder length (0: none)
    camera: Tuple[float, float, float]   # [m] camera_link origin (the optical centre)
    receiver: Tuple[float, float, float]  # [m] charging_link origin
    axle_height: float                   # [m] base_link above base_footprint (the floor)
    chassis: Tuple[float, float, float, float]  # [m] x min, x max, y min, y max of base_link's
    #                                        first collision box, floor plane

    @property
    def camera_x(self):
        """[m] camera_link ahead of base_link."""
        return self.camera[0]

    @property
    def receiver_behind_camera(self):
        """[m] the charging receiver behind the camera along x (the dock database's pad lies this
        far beyond the docking point)."""
        return self.camera[0] - self.receiver[0]

    @property
    def camera_height(self):
        """[m] the camera's optical centre above the floor."""
        return self.axle_height + self.camera[2]

    def footprint(self):
        """Corners (x, y) [m] in base_link of the chassis box and the two tyres, floor plane."""
        x0, x1, y0, y1 = self.chassis
        r, outer = self.wheel_radius, self.wheel_separation / 2 + self.wheel_width / 2
        return ((x1, y1), (x1, y0), (x0, y1), (x0, y0),
                (r, outer), (r, -outer), (-r, outer), (-r, -outer))


class StationModel(NamedTuple):
    """The station's geometry [m] in its ``station`` frame."""
    tag: Tuple[float, float, float]      # [m] tag centre
    tag_rotation: Tuple[Tuple[float, float, float], ...]  # 3x3 rows: the tag's axes in station
    body: Tuple[float, float, float, float]  # [m] x min, x max, y min, y max of the body box
    wall: Tuple[float, float, float, float]  # [m] the same of the wall behind it

    def T_station_tag(self):
        """4x4 pose of the tag (z out of its face) in the station frame."""
        t = np.eye(4)
        t[:3, :3] = self.tag_rotation
        t[:3, 3] = self.tag
        return t


def _floats(text, default):
    return [float(v) for v in (text or default).split()]


def _origin(element):
    """4x4 of an element's <origin> (identity without one)."""
    o = element.find("origin")
    attrib = o.attrib if o is not None else {}
    xyz = _floats(attrib.get("xyz"), "0 0 0")
    rpy = _floats(attrib.get("rpy"), "0 0 0")
    return geometry.transform(xyz, geometry.quaternion_from_euler(*rpy))


def _parse(text, source):
    try:
        return ET.fromstring(text)
    except ET.ParseError as e:
        raise ConfigError("URDF %s: %s" % (source, e))


class _Tree:
    """Links and joints of a parsed URDF: poses of link frames relative to each other."""

    def __init__(self, root, source):
        self.root, self.source = root, source
        self.links = {link.get("name"): link for link in root.findall("link")}
        self.joints = {j.get("name"): j for j in root.findall("joint")}
        self.parent = {}  # child link -> (parent link, T_parent_child)
        for j in self.joints.values():
            self.parent[j.find("child").get("link")] = (j.find("parent").get("link"), _origin(j))

    def link(self, name):
        if name not in self.links:
            raise ConfigError("URDF %s has no link %s" % (self.source, name))
        return self.links[name]

    def joint(self, name):
        if name not in self.joints:
            raise ConfigError("URDF %s has no joint %s" % (self.source, name))
        return self.joints[name]

    def pose(self, link, frame):
        """4x4 of ``link``'s frame in ``frame``, which must be one of its ancestors."""
        self.link(link)
        t = np.eye(4)
        while link != frame:
            if link not in self.parent:
                raise ConfigError("URDF %s: %s is not below %s" % (self.source, link, frame))
            link, t_parent = self.parent[link]
            t = t_parent @ t
        return t

    def box(self, link, frame):
        """(x min, x max, y min, y max) [m] in ``frame`` of ``link``'s first collision box."""
        for c in self.link(link).findall("collision"):
            box = c.find("geometry/box")
            if box is not None:
                sx, sy, _ = _floats(box.get("size"), "")
                t = self.pose(link, frame) @ _origin(c)
                corners = np.array([[a * sx / 2, b * sy / 2, 0.0, 1.0]
                                    for a in (-1, 1) for b in (-1, 1)]) @ t.T
                return (float(corners[:, 0].min()), float(corners[:, 0].max()),
                        float(corners[:, 1].min()), float(corners[:, 1].max()))
        raise ConfigError("URDF %s: link %s has no collision box" % (self.source, link))

    def wheel(self, joint):
        """(radius [m], width [m]) of the joint's child link: its collision sphere or cylinder;
        the width from its visual cylinder (0 without one)."""
        link = self.link(self.joint(joint).find("child").get("link"))
        radius = None
        for shape in ("sphere", "cylinder"):
            g = link.find("collision/geometry/" + shape)
            if g is not None:
                radius = float(g.get("radius"))
                break
        if radius is None or not radius > 0:
            raise ConfigError("URDF %s: wheel %s has no collision sphere or cylinder"
                              % (self.source, link.get("name")))
        visual = link.find("visual/geometry/cylinder")
        return radius, float(visual.get("length")) if visual is not None else 0.0


def parse_robot(text, source="robot_description"):
    """RobotModel from a robot URDF's XML text; ConfigError names what is missing."""
    tree = _Tree(_parse(text, source), source)
    (radius, width), right = tree.wheel(LEFT_WHEEL_JOINT), tree.wheel(RIGHT_WHEEL_JOINT)
    if not math.isclose(radius, right[0], abs_tol=1e-9):
        raise ConfigError("URDF %s: the wheels' radii differ (%g m, %g m)"
                          % (source, radius, right[0]))
    ys = []
    for name in (LEFT_WHEEL_JOINT, RIGHT_WHEEL_JOINT):
        child = tree.joint(name).find("child").get("link")
        ys.append(tree.pose(child, BASE_LINK)[1, 3])
    camera = tree.pose(CAMERA_LINK, BASE_LINK)[:3, 3]
    receiver = tree.pose(RECEIVER_LINK, BASE_LINK)[:3, 3]
    axle = 0.0
    if BASE_LINK in tree.parent:  # REP 120: base_link above a root base_footprint
        axle = float(tree.pose(BASE_LINK, tree.parent[BASE_LINK][0])[2, 3])
    return RobotModel(radius, float(abs(ys[0] - ys[1])), width, tuple(float(v) for v in camera),
                      tuple(float(v) for v in receiver), axle, tree.box(BASE_LINK, BASE_LINK))


def parse_station(text, source="station_description"):
    """StationModel from a station URDF's XML text."""
    tree = _Tree(_parse(text, source), source)
    children = set(tree.parent)
    roots = [n for n in tree.links if n not in children]
    if len(roots) != 1:
        raise ConfigError("URDF %s has %d root links" % (source, len(roots)))
    t_tag = tree.pose(TAG_LINK, roots[0])
    return StationModel(tuple(float(v) for v in t_tag[:3, 3]),
                        tuple(tuple(float(v) for v in row) for row in t_tag[:3, :3]),
                        tree.box(STATION_BODY_LINK, roots[0]), tree.box(WALL_LINK, roots[0]))


def _read(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError as e:
        raise ConfigError("URDF %s: %s" % (path, e))


def load_robot(path):
    """RobotModel of a robot URDF file."""
    return parse_robot(_read(path), path)


def load_station(path):
    """StationModel of a station URDF file."""
    return parse_station(_read(path), path)


def package_file(*parts):
    """Path of a file of this package: beside the source tree (a checkout or devel space), else
    where rospkg finds the package (an install space)."""
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", *parts)
    if os.path.exists(here):
        return os.path.normpath(here)
    import rospkg  # not rospy: only the package path
    return os.path.join(rospkg.RosPack().get_path("autocharge"), *parts)


@functools.lru_cache(maxsize=None)
def package_robot():
    """RobotModel of the package's urdf/robot.urdf (read once): the core's defaults."""
    return load_robot(package_file("urdf", "robot.urdf"))


@functools.lru_cache(maxsize=None)
def package_station():
    """StationModel of the package's urdf/station.urdf (read once)."""
    return load_station(package_file("urdf", "station.urdf"))


def from_urdf(name):
    """A dataclass field whose default is attribute ``name`` of ``package_robot()`` (read when
    the dataclass is built without it), so a core default never repeats the URDF's number."""
    return dataclasses.field(default_factory=lambda: getattr(package_robot(), name))

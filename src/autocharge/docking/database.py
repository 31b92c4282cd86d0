"""The dock database: every charging station's identity and geometry, from one YAML file
(``config/docks.yaml``). It is the one source of station geometry for the simulation (where it
places each station, its tag and its charging pad), the docking node (which tag to look for,
how close to dock, where to stage), the monitor, the benchmark and the plots.

Frames: each dock's ``station`` frame (named as the dock's id) lies on the floor below the tag
centre, on the station's front face, x along the tag's outward normal, y along the tag's x axis
(to the right of a robot facing the tag), z up; ``x, y, yaw`` place it in the world (the
simulation's ``world``, a map on the real robot). The docking point is the camera
``distance_min`` in front of the tag on its perpendicular line, facing it; the staging pose the
same at ``staging_distance``. The charging pad is on the floor where the robot's receiver
(``charging_link`` of urdf/robot.urdf, ``receiver_x`` behind the camera) is when the camera is
at the docking point: at station x = distance_min + receiver_x, y = 0. ``receiver_x`` is the
robot's, so the file does not carry it: it comes from the robot URDF (``load_docks(path,
robot)``; the package's urdf/robot.urdf by default, autocharge.robot_model). The station's own
shape (tag height, body box) is urdf/station.urdf's (``robot_model.package_station()``).

File format (a mapping of id -> fields; units in the comments of config/docks.yaml)::

    docks:
      station:
        tag_id: 0
        x: -0.04
        ...
"""
import dataclasses
import math

import yaml

from autocharge import geometry
from autocharge.perception import tag_image
from autocharge.config import ConfigError, check
from autocharge.robot_model import from_urdf, package_file, package_station


@dataclasses.dataclass
class Dock:
    """One charging station. Units in the comments; SI."""
    id: str = "station"                 # dock id: also the name of its station frame
    tag_id: int = tag_image.DEFAULT_ID  # marker id of its tag
    tag_size: float = tag_image.DEFAULT_SIZE  # [m] edge of the tag's black square
    tag_dictionary: str = tag_image.DEFAULT_DICTIONARY
    x: float = -0.04                    # [m] station frame in the world
    y: float = 0.0                      # [m]
    yaw: float = math.pi                # [rad] direction of the tag's outward normal in the world
    distance_min: float = 0.25          # [m] camera-to-tag distance when docked
    staging_distance: float = 1.0       # [m] camera-to-tag distance of the staging pose
    receiver_x: float = from_urdf("receiver_behind_camera")  # [m] the robot's charging
    #                                     receiver behind its camera (the robot URDF's)
    pad_radius: float = 0.05            # [m] of the charging pad (drawn on the floor)

    def __post_init__(self):
        if not isinstance(self.id, str) or not self.id or "/" in self.id or " " in self.id:
            raise ConfigError("dock id %r must be a frame name (no spaces or slashes)" % (self.id,))
        self.tag_id = int(check("tag_id", self.tag_id, 0))
        self.tag_size = check("tag_size", self.tag_size, 0.01, 1.0)
        try:
            tag_image.tag_bitmap(str(self.tag_dictionary), self.tag_id, cell_px=1)
        except ValueError as e:
            raise ConfigError("dock %s: %s" % (self.id, e))
        self.x, self.y = check("x", self.x), check("y", self.y)
        self.yaw = geometry.wrap_angle(check("yaw", self.yaw))
        self.distance_min = check("distance_min", self.distance_min, 0.05, 5.0)
        self.staging_distance = check("staging_distance", self.staging_distance,
                                      self.distance_min, 10.0, low_open=True)
        self.receiver_x = check("receiver_x", self.receiver_x, -1.0, 1.0)
        self.pad_radius = check("pad_radius", self.pad_radius, 0.0, 1.0, low_open=True)

    @property
    def frame(self):
        """Name of the dock's station frame."""
        return self.id

    def T_world_station(self):
        """4x4 pose of the station frame in the world."""
        return geometry.planar_transform(self.x, self.y, self.yaw)

    def pad_centre(self):
        """(x, y) [m] of the charging pad's centre in the station frame."""
        return self.distance_min + self.receiver_x, 0.0

    def pad_in_world(self):
        """(x, y) [m] of the charging pad's centre in the world."""
        px, py = self.pad_centre()
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * px - s * py, self.y + s * px + c * py


ROBOT_KEYS = ("receiver_x",)  # Dock fields that are the robot's: from its URDF, not the file


def parse_docks(data, source="docks", robot=None):
    """Dict id -> Dock from the parsed YAML (``{"docks": {id: {field: value}}}``); ``robot`` an
    autocharge.robot_model.RobotModel (None: the package's urdf/robot.urdf)."""
    if not isinstance(data, dict) or not isinstance(data.get("docks"), dict) or not data["docks"]:
        raise ConfigError("%s: expected a mapping 'docks: {<id>: {...}}' with at least one dock"
                          % source)
    fields = {f.name for f in dataclasses.fields(Dock)} - set(ROBOT_KEYS)
    out = {}
    for dock_id, values in data["docks"].items():
        values = dict(values or {})
        unknown = sorted(set(values) - fields)
        if unknown:
            raise ConfigError("%s: dock %s has unknown keys %s (known: %s)"
                              % (source, dock_id, unknown, sorted(fields - {"id"}))
                              + (" (receiver_x is the robot URDF's charging_link)"
                                 if "receiver_x" in unknown else ""))
        if robot is not None:
            values["receiver_x"] = robot.receiver_behind_camera
        out[str(dock_id)] = Dock(id=str(dock_id), **values)
    tags = [(d.tag_dictionary, d.tag_id) for d in out.values()]
    if len(set(tags)) != len(tags):
        raise ConfigError("%s: two docks carry the same tag" % source)
    return out


def load_docks(path, robot=None):
    """Dict id -> Dock from a YAML file (see the module docstring); ``robot`` as parse_docks."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError("dock database %s: %s" % (path, e))
    return parse_docks(data, path, robot)


def package_docks():
    """Dict id -> Dock of the package's config/docks.yaml (the benchmark's and plots' default)."""
    return load_docks(package_file("config", "docks.yaml"))


def station_outline(dock, body=None):
    """(xs, ys) [m] in the world of a dock's station body as a closed polygon; ``body`` (x min,
    x max, y min, y max) [m] in the station frame, default urdf/station.urdf's box."""
    x0, x1, y0, y1 = body or package_station().body
    c, s = math.cos(dock.yaw), math.sin(dock.yaw)
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0))
    return ([dock.x + c * x - s * y for x, y in corners],
            [dock.y + s * x + c * y for x, y in corners])


def first_dock(docks):
    """The first dock of a database (its file order): the one a run without a dock id uses."""
    return next(iter(docks.values()))

"""Private parameters (``~name``) into a core dataclass: read once, validated, logged once."""
import dataclasses
import difflib

import rospy

from autocharge.config import ConfigError, describe
from autocharge.robot_model import load_robot, package_file, parse_robot

_warned = set()  # unknown parameter names already reported
WARN_PERIOD = 5.0  # [s] every node's throttle of a repeated warning about bad input
OVERRIDE_TOLERANCE = 1e-4  # [m] a parameter further than this from its URDF default is warned of


def load(cls, *others, node_name=None, namespace="~", subspaces=(), defaults=None, given=None):
    """Read every field of dataclass ``cls`` from ``<namespace><field>`` (falling back to the
    dataclass default), build and validate it, log it once at INFO and return it.

    ``others``: the other dataclasses the node reads from the same namespace; a parameter there
    that none of them has (a misspelt key that would silently fall back to a default) is warned
    of once, with the nearest valid name. ``subspaces``: names of sub-namespaces the node reads
    on their own (e.g. "smooth"), not warned of here. ``defaults``: {field: value} taken from
    the robot's URDF (robot_model() below) where the parameter is not set; a parameter that is
    set overrides it, with a warning when the two differ. ``given``: {field: value} the caller
    sets (a parameter of another name or unit, read into another dataclass); those fields are
    not read. A bad value is fatal with a message naming the parameter: the node must not start
    with it.
    """
    name = node_name or rospy.get_name()
    values = {}
    given = given or {}
    for f in dataclasses.fields(cls):
        if f.name not in given and rospy.has_param(namespace + f.name):
            values[f.name] = rospy.get_param(namespace + f.name)
    warn_unknown((cls,) + others, namespace, name, subspaces)
    defaults = defaults or {}
    overridden = sorted(set(defaults) & set(values))
    values = dict(defaults, **values, **given)
    try:
        cfg = cls(**values)
    except (ConfigError, TypeError, ValueError) as e:
        rospy.logfatal("%s: bad parameter: %s", name, e)
        raise
    for key in overridden:
        if abs(getattr(cfg, key) - defaults[key]) > OVERRIDE_TOLERANCE:
            rospy.logwarn("%s: parameter %s=%g overrides the robot URDF's %g", name, key,
                          getattr(cfg, key), defaults[key])
    rospy.loginfo("%s parameters: %s", name, describe(cfg))
    return cfg


def unknown_names(given, classes):
    """[(name, nearest valid name or None)] of the ``given`` parameter names (first path
    component: a sub-namespace counts as one name) that no field of ``classes`` has."""
    valid = {f.name for c in classes for f in dataclasses.fields(c)}
    out = []
    for n in sorted({g.split("/")[0] for g in given}):
        if n not in valid:
            close = difflib.get_close_matches(n, valid, n=1, cutoff=0.6)
            out.append((n, close[0] if close else None))
    return out


def warn_unknown(classes, namespace="~", node_name=None, subspaces=()):
    """Warn (once each) of the parameters under ``namespace`` that no field of ``classes`` has
    (those under the sub-namespaces ``subspaces`` aside)."""
    prefix = rospy.resolve_name(namespace).rstrip("/") + "/"
    given = [p[len(prefix):] for p in rospy.get_param_names() if p.startswith(prefix)
             and p[len(prefix):].split("/")[0] not in subspaces]
    for n, close in unknown_names(given, classes):
        if (prefix, n) in _warned:
            continue
        _warned.add((prefix, n))
        rospy.logwarn("%s: unknown parameter %s%s is ignored%s", node_name or rospy.get_name(),
                      prefix, n, " (did you mean %s?)" % close if close else "")


def robot_model(node_name=None):
    """The robot's geometry (autocharge.robot_model.RobotModel) from the ``robot_description``
    parameter, as robot_state_publisher reads it, else from the package's urdf/robot.urdf;
    logged once. A description that lacks a part is fatal, as a bad parameter."""
    name = node_name or rospy.get_name()
    try:
        if rospy.has_param("robot_description"):
            source = rospy.resolve_name("robot_description")
            model = parse_robot(rospy.get_param("robot_description"), source)
        else:
            source = package_file("urdf", "robot.urdf")
            model = load_robot(source)
    except ConfigError as e:
        rospy.logfatal("%s: bad robot description: %s", name, e)
        raise
    rospy.loginfo("%s: robot geometry from %s: wheel_radius=%g m, wheel_separation=%g m, "
                  "camera_x=%g m, receiver %g m behind the camera", name, source,
                  model.wheel_radius, model.wheel_separation, model.camera_x,
                  model.receiver_behind_camera)
    return model


def wheel_defaults(model):
    """{wheel_radius, wheel_separation} [m] of a RobotModel, as ``load(defaults=...)``."""
    return {"wheel_radius": model.wheel_radius, "wheel_separation": model.wheel_separation}

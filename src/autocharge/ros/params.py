"""Private parameters (``~name``) into a core dataclass: read once, validated, logged once."""
import dataclasses

import rospy

from autocharge.config import ConfigError, describe


def load(cls, node_name=None, prefix=""):
    """Read every field of dataclass ``cls`` from ``~<prefix><field>`` (falling back to the
    dataclass default), build and validate it, log it once at INFO and return it. ``prefix``
    selects a sub-namespace, e.g. "smooth/".

    A bad value is fatal with a message naming the parameter: the node must not start with it.
    """
    values = {}
    for f in dataclasses.fields(cls):
        if rospy.has_param("~" + prefix + f.name):
            values[f.name] = rospy.get_param("~" + prefix + f.name)
    try:
        cfg = cls(**values)
    except (ConfigError, TypeError, ValueError) as e:
        rospy.logfatal("%s: bad parameter: %s", node_name or rospy.get_name(), e)
        raise
    rospy.loginfo("%s %sparameters: %s", node_name or rospy.get_name(), prefix, describe(cfg))
    return cfg

"""Parameter validation shared by every core class (no ROS here).

Each core module defines a ``@dataclass`` of its parameters with SI units in the field
comments; ``check()`` below is what their ``__post_init__`` uses, so a bad value fails once,
at start-up, with a message that names the parameter.
"""
import dataclasses
import math


class ConfigError(ValueError):
    """A parameter is missing, of the wrong type or outside its range."""


def check(name, value, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as float if it is finite and inside [low, high] (open ends optional)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError("parameter %s=%r is not a number" % (name, value))
    if not math.isfinite(v):
        raise ConfigError("parameter %s=%r is not finite" % (name, value))
    if low is not None and (v < low or (low_open and v == low)):
        raise ConfigError("parameter %s=%g must be %s %g" % (name, v, ">" if low_open else ">=", low))
    if high is not None and (v > high or (high_open and v == high)):
        raise ConfigError("parameter %s=%g must be %s %g" % (name, v, "<" if high_open else "<=", high))
    return v


def describe(cfg):
    """One line ``name=value, ...`` for the start-up log."""
    return ", ".join("%s=%r" % (f.name, getattr(cfg, f.name)) for f in dataclasses.fields(cfg))

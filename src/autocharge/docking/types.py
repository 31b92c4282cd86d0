"""The types every docking core shares (no ROS here): the states all of them end in, the
command each cycle returns, the tag measurement each cycle takes, and the typed failures.

A core (``autocharge.docking.smooth``, ``.thesis``, ``.undocking``) is one class with
``update(t, measurement, odom_pose, charging) -> Command``; ``autocharge.docking.server`` runs
it for an action goal and maps ``Command.error.code`` to the action's result code.
"""
from typing import NamedTuple, Optional

from autocharge.docking.measurement import DistanceAngle
from autocharge.geometry import Pose2D

DOCKED, WAITING_FOR_CHARGE, CHARGING, FAILED = "docked", "waiting_for_charge", "charging", "failed"
FINAL_STATES = (DOCKED, CHARGING, FAILED)


class DockingError(Exception):
    """A docking that cannot succeed. ``code`` names it for the ROS layer's result codes."""
    code = "failed"


class FailedToDetectDock(DockingError):
    """The tag was not found (search exhausted) or not seen while it had to be in view."""
    code = "failed_to_detect_dock"


class FailedToControl(DockingError):
    """The docking point was not reached within tolerance in 1 + max_retries approaches."""
    code = "failed_to_control"


class FailedToCharge(DockingError):
    """Docked within tolerance, but charging did not start in 1 + max_retries attempts."""
    code = "failed_to_charge"


class DockingTimeout(DockingError):
    """The docking took longer than time_limit."""
    code = "timeout"


class TagMeasurement(NamedTuple):
    stamp: float                   # [s] time the camera frame was taken
    distance_angle: DistanceAngle  # d [m], theta [rad], epsilon [rad]
    odom_pose: Pose2D              # base_link in odom at ``stamp``


class Command(NamedTuple):
    state: str
    linear: float                  # [m/s]
    angular: float                 # [rad/s]
    retries: int                   # [-] approaches begun again so far
    lateral_error: float           # [m] estimated camera offset from the line (NaN: no estimate)
    heading_error: float           # [rad] estimated heading error against facing the tag
    distance_error: float          # [m] estimated camera distance beyond the docking point
    error: Optional[DockingError]  # set in state FAILED
    message: str                   # why the last state change happened

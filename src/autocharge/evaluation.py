"""Judging one docking run from the simulation's ground truth (not used on the real robot).

Frames: the ``station`` frame lies on the floor below the tag centre, x along the tag's
outward normal, y along the tag's x axis (the right of a robot facing the tag), z up. The
docking point is the camera at distance ``distance_min`` [m] in front of the tag on its
perpendicular line, the robot facing the tag (heading pi in the station frame).

Errors at the end of a run, from the true camera pose (x, y, yaw) in the station frame:
lateral [m] = y, heading [rad] = wrap(yaw - pi), distance [m] = x - distance_min
(negative: closer than the docking point).
"""
import math
from dataclasses import dataclass
from typing import NamedTuple, Optional

from autocharge.config import check
from autocharge.geometry import wrap_angle

DOCKED, CONTACT, TAG_LOST, LEFT_ENVELOPE, TIME_LIMIT = (
    "docked", "contact", "tag_lost", "left_envelope", "time_limit")


@dataclass
class EvaluationConfig:
    distance_min: float = 0.25    # [m] docking distance camera-to-tag (as the controller's)
    time_limit: float = 120.0     # [s] sim time allowed for one docking
    settle_speed: float = 0.002   # [m/s] docked once the controller says so and slower than this
    tag_lost_limit: float = 5.0   # [s] sim time in tag_lost before the run counts as failed
    envelope_radius: float = 4.5  # [m] farther than this from the tag: left the envelope

    def __post_init__(self):
        for name in ("distance_min", "time_limit", "settle_speed", "tag_lost_limit",
                     "envelope_radius"):
            setattr(self, name, check(name, getattr(self, name), 0.0, low_open=True))


class Outcome(NamedTuple):
    result: str               # DOCKED or one of the failure reasons
    lateral_error: float      # [m]
    heading_error: float      # [rad]
    distance_error: float     # [m]
    time: float               # [s] sim time from start to outcome
    path_length: float        # [m] travelled by the camera
    min_clearance: float      # [m] smallest camera x in the station frame seen

    @property
    def docked(self):
        return self.result == DOCKED


class DockEvaluator:
    """Feed ``update()`` with the true camera pose in the station frame; it returns an
    Outcome once the run has ended (and the same Outcome afterwards), else None."""

    def __init__(self, config=None):
        self.config = config or EvaluationConfig()
        self.start_time = None          # [s]
        self.last_xy = None             # [m]
        self.path_length = 0.0          # [m]
        self.min_clearance = math.inf   # [m]
        self.contact_time = None        # [s] first contact with the station before docking
        self.tag_lost_since = None      # [s]
        self.outcome = None             # type: Optional[Outcome]

    def errors(self, x, y, yaw):
        """(lateral [m], heading [rad], distance [m]) errors of a camera pose in the station frame."""
        return y, wrap_angle(yaw - math.pi), x - self.config.distance_min

    def update(self, t, x, y, yaw, speed, phase, contact):
        """One ground-truth sample: time [s], camera pose in the station frame [m, m, rad], its
        speed [m/s], the controller's last phase (string) and whether the robot touches the
        station or wall."""
        if self.outcome is not None:
            return self.outcome
        c = self.config
        if self.start_time is None:
            self.start_time = t
        if self.last_xy is not None:
            self.path_length += math.hypot(x - self.last_xy[0], y - self.last_xy[1])
        self.last_xy = (x, y)
        self.min_clearance = min(self.min_clearance, x)
        elapsed = t - self.start_time
        result = None
        if contact:
            result = CONTACT
        elif phase == "docked" and abs(speed) < c.settle_speed:
            result = DOCKED
        elif math.hypot(x, y) > c.envelope_radius or x < 0.0:
            result = LEFT_ENVELOPE
        elif elapsed > c.time_limit:
            result = TIME_LIMIT
        else:
            if phase == "tag_lost":
                self.tag_lost_since = t if self.tag_lost_since is None else self.tag_lost_since
                if t - self.tag_lost_since > c.tag_lost_limit:
                    result = TAG_LOST
            else:
                self.tag_lost_since = None
        if result is None:
            return None
        lateral, heading, distance = self.errors(x, y, yaw)
        self.outcome = Outcome(result, lateral, heading, distance, elapsed, self.path_length,
                               self.min_clearance)
        return self.outcome


def summary_line(outcome, real_time_factor):
    """The demo's one machine-readable line (errors in mm and deg, for a person)."""
    return ("docked: %s result: %s lateral_error_mm: %.1f heading_error_deg: %.2f "
            "distance_error_mm: %.1f sim_time_s: %.1f real_time_factor: %.2f"
            % ("yes" if outcome.docked else "no", outcome.result, outcome.lateral_error * 1e3,
               math.degrees(outcome.heading_error), outcome.distance_error * 1e3, outcome.time,
               real_time_factor))

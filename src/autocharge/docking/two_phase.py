"""The two-phase docking controller of the thesis (3.2, 4.2.2, figures 3.10, 4.8, 4.13, 4.14).

Inputs each cycle: distance d [m], angle theta [rad], orientation epsilon [rad] (sign
conventions in ``autocharge.docking.measurement``: theta > 0 on the tag's +x side, i.e. the robot's right
when it faces the tag; epsilon > 0 turned counterclockwise). Output: a body twist
(linear [m/s], angular [rad/s], counterclockwise positive) and the phase.

Speeds (thesis 4.2.2, "SpeedsFunction"), with the distance ratio ``r = d / d_max``::

    V_lin = V_min + (V_max - V_min) r       (the text's "V_max - V_max" is a typo)
    V_ang = twist r                          (twist = +-twist_max, +-max_twist2 or 0)

``r`` is clamped to [0, 1] so that beyond d_max the speeds saturate at V_max and twist
instead of growing without bound (the thesis starts within d_max, where this changes nothing).

Desired orientation of phase 1 (thesis 3.2)::

    Phi = Phi_min + (Phi_max - Phi_min) r + Phi_ang theta

In the thesis Phi is a magnitude, compared with |orientation|, and the robot turns to the side
that brings it back to the perpendicular line. Geometry fixes that side: a robot at theta > 0
reaches the line by heading to its left, epsilon > 0; at theta < 0 by epsilon < 0. The
``Phi_ang theta`` term exists, the thesis says, because the tag sits off-centre in the image on
the side the robot comes from, which leaves more room to turn towards the line the farther off
the line the robot is. That holds mirror-symmetrically on both sides, so the consistent rule
uses |theta|, and the signed desired orientation is::

    Phi_signed = sign(theta) (Phi_min + (Phi_max - Phi_min) r + Phi_ang |theta|)

Phase 1 (|theta| > max_angle), figure 4.8: the four cases (left/right of the line, orientation
below/above Phi) reduce to "turn towards Phi_signed": V_ang = +twist_max r (counterclockwise)
when epsilon < Phi_signed, -twist_max r (clockwise) when epsilon > Phi_signed. The thesis's
pseudo-code repeats one condition in both branches; the text of 3.2 ("as long as |orientation|
is lower than Phi, turn to decrease the gap; if higher, rotate to the other side") gives this
rule, which the unit tests check case by case.

Phase 2 (|theta| <= max_angle), figure 4.14: epsilon > tolerance -> V_ang = -max_twist2 r
(clockwise back), epsilon < -tolerance -> +max_twist2 r, else 0; V_lin as above throughout.

Stop (figure 3.10): d < d_min -> zero twist, phase DOCKED. Docked latches until ``reset()``, so
measurement noise around d_min cannot make the robot creep on (not in the thesis, which
re-evaluates every cycle). No input for ``tag_timeout`` -> zero twist, TAG_LOST, until the tag
is seen again.
"""
import math
from dataclasses import dataclass
from typing import NamedTuple

from autocharge.config import ConfigError, check
from autocharge.docking.types import DOCKED
from autocharge.geometry import all_finite

WAITING, PHASE1, PHASE2, TAG_LOST = "waiting", "phase1", "phase2", "tag_lost"
PHASES = (WAITING, PHASE1, PHASE2, TAG_LOST, DOCKED)  # every phase (DockingState has each)


@dataclass
class DockingConfig:
    distance_min: float = 0.25           # [m] d_min: docking distance camera-to-tag, stop below
    distance_max: float = 3.0            # [m] d_max: distance where speeds reach V_max, twist
    v_min: float = 0.03                  # [m/s] V_min: linear speed at d = 0
    v_max: float = 0.15                  # [m/s] V_max: linear speed at d >= d_max
    phi_min: float = 0.10                # [rad] Phi_min: desired orientation at d = 0, theta = 0
    phi_max: float = 0.45                # [rad] Phi_max: desired orientation at d = d_max
    phi_ang: float = 0.5                 # [rad/rad] Phi_ang: growth of Phi with |theta|
    twist_max: float = 0.5               # [rad/s] phase-1 angular speed at d >= d_max
    max_angle: float = 0.03              # [rad] |theta| below which phase 2 runs
    orientation_tolerance: float = 0.02  # [rad] epsilon_min: phase-2 orientation tolerance
    max_twist2: float = 0.3              # [rad/s] phase-2 angular speed at d >= d_max
    tag_timeout: float = 1.0             # [s] no input for this long: stop (TAG_LOST)

    def __post_init__(self):
        pos = dict(low=0.0, low_open=True)
        self.distance_min = check("distance_min", self.distance_min, **pos)
        self.distance_max = check("distance_max", self.distance_max, **pos)
        if self.distance_max <= self.distance_min:
            raise ConfigError("parameter distance_max=%g must be > distance_min=%g"
                              % (self.distance_max, self.distance_min))
        self.v_min = check("v_min", self.v_min, 0.0)
        self.v_max = check("v_max", self.v_max, self.v_min)
        self.phi_min = check("phi_min", self.phi_min, 0.0, math.pi / 2)
        self.phi_max = check("phi_max", self.phi_max, 0.0, math.pi / 2)
        self.phi_ang = check("phi_ang", self.phi_ang, 0.0)
        self.twist_max = check("twist_max", self.twist_max, 0.0)
        self.max_angle = check("max_angle", self.max_angle, 0.0, math.pi / 2, low_open=True)
        self.orientation_tolerance = check("orientation_tolerance", self.orientation_tolerance,
                                           0.0, math.pi / 2)
        self.max_twist2 = check("max_twist2", self.max_twist2, 0.0)
        self.tag_timeout = check("tag_timeout", self.tag_timeout, **pos)


class PhaseCommand(NamedTuple):
    phase: str
    linear: float               # [m/s]
    angular: float              # [rad/s]
    desired_orientation: float  # [rad] signed Phi in phase 1, NaN otherwise


class DockingController:
    """``update(distance, angle, orientation, t)`` per measurement; ``check_timeout(t)`` from a
    timer. Time ``t`` in float seconds (sim or wall clock, whichever the caller runs on)."""

    def __init__(self, config=None):
        self.config = config or DockingConfig()
        self.reset()

    def reset(self):
        self.phase = WAITING
        self.last_input_time = None  # [s]

    def ratio(self, distance):
        """r = d / d_max clamped to [0, 1] (see module docstring)."""
        return min(max(distance / self.config.distance_max, 0.0), 1.0)

    def desired_orientation(self, distance, angle):
        """Signed Phi [rad] of phase 1 (thesis 3.2, sign rule in the module docstring)."""
        c = self.config
        magnitude = c.phi_min + (c.phi_max - c.phi_min) * self.ratio(distance) + c.phi_ang * abs(angle)
        return math.copysign(magnitude, angle)

    def linear_speed(self, distance):
        """V_lin [m/s] = V_min + (V_max - V_min) r (thesis 4.2.2)."""
        c = self.config
        return c.v_min + (c.v_max - c.v_min) * self.ratio(distance)

    def update(self, distance, angle, orientation, t):
        """One control step (thesis figure 3.10). Raises ValueError for non-finite input."""
        if not all_finite(distance, angle, orientation, t):
            raise ValueError("non-finite docking input d=%r theta=%r epsilon=%r t=%r"
                             % (distance, angle, orientation, t))
        if distance < 0.0:
            raise ValueError("negative distance %r" % (distance,))
        c = self.config
        self.last_input_time = t
        nan = float("nan")
        if self.phase == DOCKED or distance < c.distance_min:
            self.phase = DOCKED
            return PhaseCommand(DOCKED, 0.0, 0.0, nan)
        r = self.ratio(distance)
        v = self.linear_speed(distance)
        if abs(angle) > c.max_angle:
            self.phase = PHASE1
            phi = self.desired_orientation(distance, angle)
            twist = c.twist_max if orientation < phi else -c.twist_max
            return PhaseCommand(PHASE1, v, twist * r, phi)
        self.phase = PHASE2
        if orientation > c.orientation_tolerance:
            twist = -c.max_twist2
        elif orientation < -c.orientation_tolerance:
            twist = c.max_twist2
        else:
            twist = 0.0
        return PhaseCommand(PHASE2, v, twist * r, nan)

    def check_timeout(self, t):
        """Return a stop PhaseCommand when no input came for tag_timeout [s], else None.

        Before the first input the controller stays WAITING (stopped) without a timeout.
        A docked controller stays docked.
        """
        nan = float("nan")
        if self.phase == DOCKED:
            return None
        if self.last_input_time is None:
            return PhaseCommand(WAITING, 0.0, 0.0, nan)
        if t - self.last_input_time > self.config.tag_timeout:
            self.phase = TAG_LOST
            return PhaseCommand(TAG_LOST, 0.0, 0.0, nan)
        return None

"""Wheel odometry from encoder ticks (thesis 5.4.2), with a pose covariance.

Input: the ticks each wheel counted since the previous message (signed by the driven
direction) and the message's arrival time [s]. Output: pose (x [m], y [m], yaw [rad]) in the
odometry frame, body twist (v [m/s], w [rad/s]) and wheel speeds (wl, wr [rad/s]).

Differences from the thesis, on purpose:
- The speed uses the actual interval between two messages, not an assumed 0.1 s, unless
  ``tick_period`` gives the period the device counted each message's ticks over (the
  firmware counts exactly 100 ms on its own clock): then host arrival jitter, which
  bunches messages a few ms apart on a busy host, cannot turn one tick into a huge speed.
- The angular speed uses the difference of the wheel speeds (autocharge.kinematics).
- The pose follows the exact arc of each step instead of the thesis's Euler step (which moves
  along the old heading): with distance ds and turn dth of one step, the robot moves along the
  chord of the arc, of length ds * sinc(dth / 2), in the direction yaw + dth / 2. For a
  straight step this is the midpoint rule; it is exact for a constant-curvature step.
- The pose integrates ticks, never speeds: a late or jittery message changes the reported
  speed but not the distance travelled.

Covariance model (Siegwart & Nourbakhsh, Introduction to Autonomous Mobile Robots, 5.2.4):
the distance each wheel travels in a step has variance ``slip_variance * |ds_wheel|``
[m^2] (slip and uneven floor grow with distance, none while standing). It is propagated through
the midpoint step's Jacobians: P' = Fp P Fp^T + Fw diag(var_r, var_l) Fw^T. The wheel speeds'
variance is that of the tick quantisation: the count over an interval is off by up to one
tick either way (triangular, variance 1/6 tick^2), so var(w_wheel) = (2 pi / N)^2 / (6 dt^2).
"""
import dataclasses
import math
from typing import Optional

import numpy as np

from autocharge import geometry, kinematics
from autocharge.config import check
from autocharge.robot_model import from_urdf

# Status of one update's speed estimate.
SPEED_OK = "ok"              # speeds from this message's ticks and the actual interval
SPEED_FIRST = "first"        # first message: no interval yet
SPEED_GAP = "gap"            # interval longer than max_interval: no speed from it
SPEED_TIME_JUMP = "time_jump"  # arrival time not after the previous one (clock reset)


class OdometryInputError(ValueError):
    """A tick message that is not a plausible count (NaN/inf, or absurdly large)."""


@dataclasses.dataclass
class OdometryConfig:
    ticks_per_revolution: float = 40.0  # [ticks/rev] edges counted per turn (20 slots, 2 edges)
    wheel_radius: float = from_urdf("wheel_radius")  # [m] default: urdf/robot.urdf's
    wheel_separation: float = from_urdf("wheel_separation")  # [m] between the wheels' contact
    #                                     points; default: urdf/robot.urdf's
    max_interval: float = 0.5           # [s] longer gaps between messages give no speed
    max_ticks: float = 100.0            # [ticks] larger counts in one message are rejected
    slip_variance: float = 0.001        # [m^2/m] variance of a wheel's distance per metre
    tick_period: float = 0.0            # [s] device's counting period of one message's
                                        # ticks; 0 = the actual arrival interval

    def __post_init__(self):
        self.ticks_per_revolution = check("ticks_per_revolution", self.ticks_per_revolution,
                                          0.0, None, low_open=True)
        self.wheel_radius = check("wheel_radius", self.wheel_radius, 0.0, 1.0, low_open=True)
        self.wheel_separation = check("wheel_separation", self.wheel_separation, 0.0, 5.0,
                                      low_open=True)
        self.max_interval = check("max_interval", self.max_interval, 0.0, 60.0, low_open=True)
        self.max_ticks = check("max_ticks", self.max_ticks, 0.0, None, low_open=True)
        self.slip_variance = check("slip_variance", self.slip_variance, 0.0, 1.0)
        self.tick_period = check("tick_period", self.tick_period, 0.0, 60.0)


@dataclasses.dataclass
class OdometryState:
    """What one update produced. Speeds are None when ``speed_status`` is not SPEED_OK."""
    t: float                      # [s] arrival time of the message
    x: float                      # [m]
    y: float                      # [m]
    yaw: float                    # [rad] in [-pi, pi)
    pose_covariance: np.ndarray   # 3x3 over (x [m], y [m], yaw [rad])
    speed_status: str
    interval: Optional[float]     # [s] since the previous message (None for the first)
    v: Optional[float] = None     # [m/s]
    w: Optional[float] = None     # [rad/s]
    wl: Optional[float] = None    # [rad/s] left wheel
    wr: Optional[float] = None    # [rad/s] right wheel
    wheel_speed_variance: Optional[float] = None  # [rad^2/s^2] each wheel
    v_variance: Optional[float] = None            # [m^2/s^2]
    w_variance: Optional[float] = None            # [rad^2/s^2]


def _sinc(x):
    """sin(x)/x, with its series near 0."""
    if abs(x) < 1e-4:
        return 1.0 - x * x / 6.0
    return math.sin(x) / x


class Odometry:
    """Integrates tick messages into a planar pose; one ``update()`` per message."""

    def __init__(self, config=None):
        self.config = config if config is not None else OdometryConfig()
        c = self.config
        self._rad_per_tick = 2.0 * math.pi / c.ticks_per_revolution  # [rad] wheel turn a tick
        self.x = 0.0    # [m]
        self.y = 0.0    # [m]
        self.yaw = 0.0  # [rad]
        self.covariance = np.zeros((3, 3))  # over (x, y, yaw)
        self._t_prev = None  # [s] arrival time of the previous message (accepted or not)

    def update(self, left_ticks, right_ticks, t):
        """Integrate one message: ticks counted since the previous one, arrival time t [s].

        Returns an OdometryState. Raises OdometryInputError (pose untouched) for a count that
        is NaN/inf or above ``max_ticks``; the interval then restarts at ``t``, since the
        rejected message's ticks are lost and must not be spread over the next interval.
        Raises ValueError for a non-finite time.
        """
        if not geometry.all_finite(t):
            raise ValueError("odometry time %r is not finite" % (t,))
        t = float(t)
        t_prev, self._t_prev = self._t_prev, t
        if not geometry.all_finite(left_ticks, right_ticks):
            raise OdometryInputError("tick counts (%r, %r) are not finite"
                                     % (left_ticks, right_ticks))
        left, right = float(left_ticks), float(right_ticks)
        if max(abs(left), abs(right)) > self.config.max_ticks:
            raise OdometryInputError("tick counts (%g, %g) exceed max_ticks=%g in one message"
                                     % (left, right, self.config.max_ticks))

        c = self.config
        turn_l = left * self._rad_per_tick   # [rad] wheel turns this step
        turn_r = right * self._rad_per_tick
        ds_l = turn_l * c.wheel_radius       # [m] wheel travel this step
        ds_r = turn_r * c.wheel_radius
        self._integrate(ds_l, ds_r)

        interval = None if t_prev is None else t - t_prev
        if interval is None:
            status = SPEED_FIRST
        elif interval <= 0.0:
            status = SPEED_TIME_JUMP
        elif interval > c.max_interval:
            status = SPEED_GAP
        else:
            status = SPEED_OK
        state = OdometryState(t=t, x=self.x, y=self.y, yaw=self.yaw,
                              pose_covariance=self.covariance.copy(),
                              speed_status=status, interval=interval)
        if status == SPEED_OK:
            # Thesis 5.4.2: wheel speed = ticks * (angle per tick) / interval, then the
            # differential-drive relations (kinematics.body_twist). The interval is the
            # device's counting period when it is known (tick_period), else the arrival one.
            period = c.tick_period if c.tick_period > 0.0 else interval
            state.wl = turn_l / period
            state.wr = turn_r / period
            state.v, state.w = kinematics.body_twist(state.wl, state.wr, c.wheel_separation,
                                                     c.wheel_radius)
            var = self._rad_per_tick ** 2 / (6.0 * period ** 2)
            state.wheel_speed_variance = var
            # v = r (wl + wr) / 2, w = r (wr - wl) / b with independent, equal wheel variances.
            state.v_variance = c.wheel_radius ** 2 * var / 2.0
            state.w_variance = 2.0 * c.wheel_radius ** 2 * var / c.wheel_separation ** 2
        return state

    def _integrate(self, ds_l, ds_r):
        """Exact-arc pose step and covariance propagation for wheel travels ds_l, ds_r [m]."""
        b = self.config.wheel_separation
        ds = 0.5 * (ds_r + ds_l)        # [m] travel of base_link
        dth = (ds_r - ds_l) / b         # [rad] turn
        phi = self.yaw + 0.5 * dth      # chord direction
        chord = ds * _sinc(0.5 * dth)   # [m]
        cphi, sphi = math.cos(phi), math.sin(phi)

        # Jacobians of the midpoint step (Siegwart 5.2.4); close enough for the arc step,
        # whose chord differs from ds by O(dth^2).
        fp = np.array([[1.0, 0.0, -ds * sphi],
                       [0.0, 1.0, ds * cphi],
                       [0.0, 0.0, 1.0]])
        k = ds / (2.0 * b)
        fw = np.array([[0.5 * cphi - k * sphi, 0.5 * cphi + k * sphi],
                       [0.5 * sphi + k * cphi, 0.5 * sphi - k * cphi],
                       [1.0 / b, -1.0 / b]])
        q = np.diag([self.config.slip_variance * abs(ds_r),
                     self.config.slip_variance * abs(ds_l)])
        self.covariance = fp @ self.covariance @ fp.T + fw @ q @ fw.T

        self.x += chord * cphi
        self.y += chord * sphi
        self.yaw = geometry.wrap_angle(self.yaw + dth)

    def reset(self, x=0.0, y=0.0, yaw=0.0):
        """Set the pose (x, y [m], yaw [rad]) and clear its covariance; keeps the interval."""
        self.x, self.y, self.yaw = float(x), float(y), geometry.wrap_angle(float(yaw))
        self.covariance = np.zeros((3, 3))

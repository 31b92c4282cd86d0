"""A docking controller that ends on the charger: a pose-based smooth control law to the docking
pose, a staging pose on the tag's perpendicular line, the station pose filtered and carried by
odometry, the camera's field of view kept, retries and typed failures.

Frames: the ``station`` frame of ``autocharge.sim.judge`` (floor below the tag centre, x along
the tag's outward normal, y along the tag's x axis, z up). The station's geometry is the goal's
dock's (``autocharge.docking.dock``, the dock interface): the controller asks it for the
docking point (the camera at the dock's ``distance_min`` [m] in front of the tag on its
perpendicular line, facing the tag, heading pi; base_link is then at ``(distance_min +
camera_x, 0, pi)``), the staging pose (the same with ``staging_distance``), whether it has
arrived and whether it charges. The robot's pose in the station frame comes from odometry and the
filtered station pose in odom (``autocharge.docking.station_filter``), never from one raw measurement.

Control law (Park and Kuipers, "A smooth control law for graceful motion of differential
wheeled mobile robots in 2D environments", ICRA 2011, eqs. 2 and 13; the law of Nav2's
graceful controller and docking server). Egocentric polar coordinates of the target pose T seen
from the robot: ``r`` [m] the distance, ``los`` the direction of the line of sight robot -> T,
``phi = wrap(yaw_T - los)`` the target's heading and ``delta = wrap(yaw_robot - los)`` the
robot's heading, both against the line of sight (counterclockwise positive). Curvature::

    kappa = -1/r [k_delta (delta - atan(-k_phi phi)) + (1 + k_phi / (1 + (k_phi phi)^2)) sin delta]

``delta* = atan(-k_phi phi)`` is the heading that brings the target heading onto the line of
sight (the slow subsystem, phi ~ r^k_phi); ``k_delta`` is the gain of the fast subsystem
that steers delta to it. Speed as Nav2: ``v = v_max / (1 + beta |kappa|^lambda)``, at most
``v_max r / slowdown_radius``, clamped to [v_min, v_max]; ``w = kappa v``, and when |w| exceeds
w_max, v is cut so the curvature holds.

Targets. As in Nav2's docking server the final approach aims at the docking pose projected
``target_projection`` further towards the tag, so that the spiral's singular end (r -> 0) lies
beyond the docking point. Unlike Nav2 the target also stays at most ``max(lookahead,
lookahead_ratio * distance)`` ahead of base_link along the line. With the fixed target alone
the convergence slows down as r shrinks towards target_projection (from the staging pose 20 mm
off the line: 0.5 mm and 0.6 deg left at the end, by ``predict``); a target that keeps its
distance makes the law a line follower that converges over a few lookaheads (0.01 mm).
Over the last ``align_distance`` only the heading is steered (``w = -align_gain * heading
error``), so the end heading does not carry the law's lead angle. The speed falls with the
distance left (``approach_gain``, down to ``v_creep``) so the robot stops at the docking point.
Staging aims at the staging pose projected the same way in the direction of travel; in
reverse the target moves with the robot once past the staging pose, until the approach from
there is predicted to succeed.

Field of view, kept explicitly while the tag is needed (staging forwards, final approach): the
tag's bearing ``b`` in the image must stay within ``b_max = hfov/2 - fov_margin -
atan(tag_half_width / d)`` (the whole picture inside the image with a margin). With the camera
``c`` ahead of base_link, ``db/dt = v sin(b) / d - w (1 + c cos(b) / d)``; w is clamped to the
interval that keeps ``b + fov_horizon db/dt`` inside [-b_max, b_max]. Reversing to the staging
pose turns the tag away: there the estimate rides on odometry.

States: ``searching`` (no station estimate: rotate in place, at most ``search_angle`` and
``search_timeout``; stopped while the first ``initial_measurements`` come in), ``staging``
(to the staging pose, forwards or backwards), ``approach`` (to the docking point),
``retry`` (back to the staging pose after an end error out of tolerance), ``docked``
(stopped at the docking point; final when no charging signal is given),
``waiting_for_charge``, ``charging`` (final), ``failed`` (final, with a typed error).

The charger is the truth (``autocharge.docking.pad_search``): arrived while the dock charges is a
success whatever else (own error estimate, retry, failure, time limit); arrived and not charging
within the wait (``pad_search_wait`` when out of tolerance), the pad is searched: back off
``pad_search_backoff`` (``retry``), approach the docking point moved by the pattern's next offset
(sideways, along); then, or when the time left cannot fit another, FailedToCharge (FailedToControl
if out of tolerance).

Before each approach the same law is run forwards in time from the current estimate
(``predict``, an ideal unicycle): an approach starts only when the predicted end errors are
within ``plan_share`` of the tolerances, else the robot goes (or keeps going) to the staging
pose, in reverse when it is nearer than half the staging distance beyond it. During the
approach the prediction is repeated every ``replan_period``, and an end error out of
``approach_share`` of the tolerance (predicted), or of the tolerance (measured at the docking
distance, after the charger was asked), backs off to the staging pose (``retry``), at
most ``max_retries`` times; then FailedToControl. Failures are typed (DockingError and its
subclasses, each with a ``code``) and returned in the Command, never raised: every exit path
is a zero-velocity command, and the final states hold until ``reset()``.
"""
import math
from dataclasses import dataclass
from typing import Optional

from autocharge.config import ConfigError, check
from autocharge.geometry import Pose2D, all_finite, wrap_angle
from autocharge.docking.control_law import (PredictedEnd, approach_command, approach_target,
                                            bearing_limit, camera_errors, end_within_tolerance,
                                            predict, smooth_command, tag_view)
from autocharge.docking.dock import CameraTagDock
from autocharge.docking.pad_search import PadSearch, cell_time, pattern
from autocharge.docking.station_filter import PoseFilterConfig, StationPoseFilter
from autocharge.docking.types import (CHARGING, DOCKED, FAILED, FINAL_STATES,
                                      WAITING_FOR_CHARGE, Command, DockingError,
                                      DockingTimeout, FailedToCharge, FailedToControl,
                                      FailedToDetectDock)
from autocharge.robot_model import from_urdf

SEARCHING, STAGING, APPROACH, RETRY = "searching", "staging", "approach", "retry"
MOVING_STATES = (STAGING, APPROACH, RETRY)
# every state, in the order a docking goes through them (DockingState has each)
SMOOTH_STATES = (SEARCHING, STAGING, APPROACH, RETRY, DOCKED, WAITING_FOR_CHARGE, CHARGING, FAILED)
@dataclass
class SmoothDockingConfig:
    camera_x: float = from_urdf("camera_x")  # [m] camera_link ahead of base_link (default:
    #                                     urdf/robot.urdf; the node: robot_description)
    # smooth control law (Park and Kuipers 2011), names as Nav2's
    k_phi: float = 3.0                  # [-] k1: convergence of the slow subsystem (phi)
    k_delta: float = 2.0                # [-] k2: gain steering delta to atan(-k_phi phi)
    beta: float = 0.4                   # [-] slow-down with curvature:
    lam: float = 2.0                    # [-] v = v_max / (1 + beta |kappa|^lam)
    slowdown_radius: float = 0.25       # [m] v <= v_max r / slowdown_radius near the target
    target_projection: float = 0.25     # [m] final approach: target this far beyond the docking point
    lookahead: float = 0.3              # [m] ... and at most this far ahead of base_link along the
    lookahead_ratio: float = 0.5        # [-] line, or this fraction of base_link's distance to it
    v_max: float = 0.15                 # [m/s] largest linear speed
    v_min: float = 0.02                 # [m/s] smallest linear speed of the law
    w_max: float = 0.5                  # [rad/s] largest angular speed
    approach_gain: float = 1.0          # [1/s] final approach: v <= gain * distance left
    v_creep: float = 0.01               # [m/s] final approach: speed over the last millimetres
    align_distance: float = 0.05        # [m] over the last of the approach, steer the heading only
    align_gain: float = 2.0             # [1/s] w = -align_gain * heading error there
    # field of view
    horizontal_fov: float = 1.0472      # [rad] camera's horizontal field of view (60 deg)
    fov_margin: float = 0.07            # [rad] the tag picture's edge stays this far inside the image
    fov_horizon: float = 0.3            # [s] look-ahead of the field-of-view constraint
    # tolerances and decisions
    lateral_tolerance: float = 0.004    # [m] |camera off the line| accepted at the docking point
    heading_tolerance: float = 0.014    # [rad] |heading error| accepted at the docking point
    replan_period: float = 1.0          # [s] how often the end error is predicted again
    plan_share: float = 0.5             # [-] an approach starts when its predicted end errors are
                                        #     within this share of the tolerances
    approach_share: float = 3.0         # [-] an approach goes on within this share of the
    #                                     tolerances (a real camera's estimate moves nearer)
    max_retries: int = 3                # [-] approaches again after the first
    # perception
    filter_coef: float = 0.3            # [-] weight of a new measurement in the station pose
    filter_timeout: float = 2.0         # [s] gap after which the station pose estimate restarts
    initial_measurements: int = 3       # [-] measurements averaged before the first plan
    tag_timeout: float = 1.5            # [s] tag expected in view but unseen this long: failure
    blind_distance: float = 0.10        # [m] camera this close to the docking point: tag not needed
    # search and limits
    search_delay: float = 0.5           # [s] stand still this long for a first frame before searching
    search_speed: float = 0.4           # [rad/s] rotation in place while searching (+ = ccw)
    search_angle: float = 6.2832        # [rad] largest angle turned while searching
    search_timeout: float = 30.0        # [s] longest search
    time_limit: float = 120.0           # [s] whole docking, from the first update
    wait_charge_timeout: float = 5.0    # [s] docked without charging this long: retry
    # the charger as feedback: the pad searched beside the docking point (pad_search_step 0: off)
    pad_search_step: float = 0.024      # [m] step of the searched docking points (both axes)
    pad_search_max: float = 0.03        # [m] largest lateral offset searched (beyond ~27 mm a
    #                                     0.15 m tag leaves the 60 deg image at 0.25 m)
    pad_search_along_max: float = 0.03  # [m] largest offset along the axis searched (0: sideways)
    pad_search_backoff: float = 0.15    # [m] back off this far beyond the docking pose to dock again
    pad_search_wait: float = 2.0        # [s] docked at a searched point (or out of tolerance)
    #                                     without charging this long: the next point

    def __post_init__(self):
        pos = dict(low=0.0, low_open=True)
        for name in ("lookahead", "k_phi", "k_delta",
                     "slowdown_radius", "v_max", "w_max", "approach_gain", "v_creep",
                     "lateral_tolerance", "heading_tolerance", "replan_period", "filter_timeout",
                     "tag_timeout", "search_timeout", "search_delay", "time_limit",
                     "wait_charge_timeout", "fov_horizon", "pad_search_backoff",
                     "pad_search_wait"):
            setattr(self, name, check(name, getattr(self, name), **pos))
        for name in ("camera_x", "beta", "lam", "target_projection", "lookahead_ratio",
                     "blind_distance", "align_distance", "align_gain", "search_angle",
                     "fov_margin", "pad_search_step", "pad_search_max", "pad_search_along_max"):
            setattr(self, name, check(name, getattr(self, name), 0.0))
        self.v_min = check("v_min", self.v_min, 0.0, self.v_max)
        self.v_creep = check("v_creep", self.v_creep, 0.0, self.v_max, low_open=True)
        self.search_speed = check("search_speed", self.search_speed)
        self.horizontal_fov = check("horizontal_fov", self.horizontal_fov, 0.0, math.pi, low_open=True)
        self.filter_coef = check("filter_coef", self.filter_coef, 0.0, 1.0, low_open=True)
        self.plan_share = check("plan_share", self.plan_share, 0.0, 1.0, low_open=True)
        self.approach_share = check("approach_share", self.approach_share, 0.0, 100.0, low_open=True)
        self.max_retries = int(check("max_retries", self.max_retries, 0))
        self.initial_measurements = int(check("initial_measurements", self.initial_measurements, 1))


def check_dock(config, dock):
    """Raise ConfigError when ``dock``'s tag picture does not fit into the image at its
    docking distance with the config's field of view and fov_margin."""
    if bearing_limit(config, dock, dock.docking_distance - config.pad_search_along_max) <= 0.0:
        raise ConfigError("dock %s: the tag picture does not fit into the image at distance_min "
                          "- pad_search_along_max with fov_margin=%g" % (dock.id, config.fov_margin))


class SmoothDockingController:
    """``update(t, measurement_or_None, odom_pose) -> Command`` once per control cycle; time
    ``t`` [s] on the clock of the stamps. ``dock``: the goal's dock (the dock interface; None:
    a CameraTagDock of Dock()'s defaults without a charging signal)."""

    def __init__(self, config=None, dock=None):
        self.config = config or SmoothDockingConfig()
        self.dock = dock if dock is not None else CameraTagDock(camera_x=self.config.camera_x)
        check_dock(self.config, self.dock)
        c = self.config
        self.filter = StationPoseFilter(PoseFilterConfig(c.filter_coef, c.filter_timeout),
                                        self.dock.camera_x)
        self.pad = PadSearch(pattern(c.pad_search_step, c.pad_search_max, c.pad_search_along_max),
                             cell_time(c, self.dock))
        self.reset()

    def reset(self):
        """Forget the station estimate and start a new docking with the next update."""
        self.filter.reset()
        self.state = SEARCHING
        self.retries = 0             # [-]
        self.error: Optional[DockingError] = None
        self.message = "started"
        self.start_time = None       # [s]
        self.state_time = None       # [s] when the current state began
        self.next_plan_time = None   # [s] when the end error is predicted next
        self.backward = False        # staging in reverse
        self.searched = 0.0          # [rad] turned while searching
        self.last_yaw = None         # [rad] odom yaw at the last update
        self.unseen_since = None     # [s] tag expected in view but not seen since
        self.rejected = 0            # [-] measurements refused (non-finite, out of order)
        self.prediction: Optional[PredictedEnd] = None
        self.pad.reset()
        self.point = self.dock.docking_point()  # the camera's docking point aimed at
        self.backoff_x = None        # [m] base_link x where a reverse leg may end (None: staging)
        self.off_tolerance = self.on_charger = False  # arrived out of tolerance; ... and charging

    def update(self, t, measurement, odom_pose):
        """One control cycle. ``measurement``: a TagMeasurement that came in since the last
        cycle, or None. ``odom_pose``: base_link's Pose2D in odom now. The charger's state is
        the dock's (None without a charging signal: the docking then ends in ``docked``).
        Raises ValueError for non-finite ``t`` or ``odom_pose``."""
        if not all_finite(t, tuple(odom_pose)):
            raise ValueError("smooth docking: non-finite time %r or odom pose %r" % (t, odom_pose))
        c = self.config
        charging = self.dock.is_charging(t)
        odom_pose = Pose2D(*odom_pose)
        if self.start_time is None:
            self.start_time = self.state_time = t
        if self.state == SEARCHING and self.last_yaw is not None:
            self.searched += abs(wrap_angle(odom_pose.yaw - self.last_yaw))
        self.last_yaw = odom_pose.yaw
        seen = False
        if measurement is not None:
            try:
                self.filter.update(measurement.stamp, measurement.distance_angle,
                                   Pose2D(*measurement.odom_pose))
                seen = True
            except (ValueError, TypeError):
                self.rejected += 1
        robot = self.filter.robot_in_station(odom_pose)
        self.on_charger = bool(charging) and robot is not None and self.dock.is_docked(
            robot, self.point)
        if self.state not in FINAL_STATES and t - self.start_time > c.time_limit:
            self._fail(DockingTimeout("no docking within time_limit %.0f s" % c.time_limit))
        if self.state == SEARCHING:
            w = self._search(t, robot)
            if self.state == SEARCHING:
                return self._command(0.0, w, robot)
        if self.state in MOVING_STATES and self._tag_missing(t, robot, seen):
            self._fail(FailedToDetectDock("tag expected in view but not seen for %.1f s"
                                          % c.tag_timeout))
        if self.state == WAITING_FOR_CHARGE:
            self._wait_for_charge(t, charging)
        elif self.state == APPROACH:
            self._check_approach(t, robot, charging)
        elif self.state in (STAGING, RETRY):
            self._check_staging(t, robot)
        v, w = self._drive(robot) if self.state in MOVING_STATES else (0.0, 0.0)
        return self._command(v, w, robot)

    # ---- transitions ----------------------------------------------------------------------
    def _search(self, t, robot):
        """Angular speed [rad/s] of the search; plans once the station was seen often enough."""
        c = self.config
        if self.filter.count >= c.initial_measurements:
            self._plan(t, robot, "station seen %d times" % self.filter.count)
            return 0.0
        if self.filter.age(t) <= c.tag_timeout or t - self.start_time < c.search_delay:
            return 0.0  # stand still while the first measurements come in
        if self.searched >= c.search_angle or t - self.start_time >= c.search_delay + c.search_timeout:
            self._fail(FailedToDetectDock("no tag after turning %.2f rad in %.1f s"
                                          % (self.searched, t - self.start_time)))
            return 0.0
        if robot is not None:  # seen, then lost: turn towards where it was
            return math.copysign(c.search_speed, tag_view(self.dock, robot)[1])
        return c.search_speed

    def _plan(self, t, robot, why):
        """Approach directly when the predicted end is within tolerance, else stage first."""
        if self._predicted_ok(t, robot):
            self._enter(APPROACH, t, "%s; %s" % (why, self._prediction_text()))
            return
        # closer than half the staging distance beyond the staging pose: too little room to
        # converge onto the line forwards
        s = self.dock.staging_pose()
        self.backward = robot.x < s.x + 0.5 * self.dock.staging_distance
        self._enter(STAGING, t, "%s; %s: to the staging pose %s"
                    % (why, self._prediction_text(), "in reverse" if self.backward else "forwards"))

    def _check_staging(self, t, robot):
        s = self.dock.staging_pose()
        if self.backward:
            if robot.x >= self._backoff_x() and self._predicted_ok(t, robot):
                self._enter(APPROACH, t, "%s line passed in reverse; %s" % (
                    "staging" if self.backoff_x is None else "back-off", self._prediction_text()))
            elif robot.x > s.x + self.dock.staging_distance:
                self.backward = False  # not aligned after that far: come back forwards
                self.message = "staging: not aligned in reverse, forwards again"
            return
        if robot.x <= s.x:  # through the staging line forwards
            if self._predicted_ok(t, robot):
                self._enter(APPROACH, t, "staging line reached; " + self._prediction_text())
            else:
                self._retry(t, FailedToControl, "staging line reached; " + self._prediction_text())
        elif t >= self.next_plan_time and self._predicted_ok(t, robot):
            self._enter(APPROACH, t, self._prediction_text())

    def _check_approach(self, t, robot, charging):
        c = self.config
        lateral, heading, distance = camera_errors(self.dock, robot, self.point)
        if self.dock.is_docked(robot, self.point):
            if not end_within_tolerance(c, lateral, heading):
                why = "end error %.1f mm %.2f deg out of tolerance" % (lateral * 1e3,
                                                                       math.degrees(heading))
                if charging is None:
                    self._retry(t, FailedToControl, why)
                else:  # the charger may say otherwise: ask it first
                    self._enter(WAITING_FOR_CHARGE, t, why + ", waiting for charge")
                    self.off_tolerance = True
            elif charging is None:
                self._enter(DOCKED, t, "docked")
            else:
                self._enter(WAITING_FOR_CHARGE, t, "docked, waiting for charge")
        elif t >= self.next_plan_time and distance > c.blind_distance:
            if not self._predicted_ok(t, robot, share=c.approach_share):
                self._retry(t, FailedToControl, self._prediction_text())

    def _wait_for_charge(self, t, charging):
        c = self.config
        searching = self.off_tolerance or self.pad.index > 0
        wait = c.pad_search_wait if searching else c.wait_charge_timeout
        deadline = self.start_time + c.time_limit  # [s] the time_limit's
        if charging:
            self._enter(CHARGING, t, "charging %+.0f mm along, %+.0f mm beside"
                        % tuple(1e3 * o for o in self.pad.offset) if self.pad.index else "charging")
        elif t - self.state_time <= wait:
            return
        elif self.pad.next(t, deadline) is not None:
            self._search_pad(t)
        elif self.off_tolerance:
            self._retry(t, FailedToControl, self.message.replace("waiting for charge",
                                                                 "not charging"))
        elif self.pad.offsets:
            self._fail(FailedToCharge("not charging at the docking point nor at %d of %d offsets (%.0f s"
                                      " left)" % (self.pad.index, len(self.pad.offsets), deadline - t)))
        else:
            self._retry(t, FailedToCharge, "not charging %.1f s after docking" % wait)

    def _search_pad(self, t):
        """Back off a short way, then dock again at the pad search's next offset."""
        along, lateral = self.pad.offset
        self.point = self.dock.docking_point(along, lateral)
        self.backoff_x = self.dock.docking_pose(along).x + self.config.pad_search_backoff
        self.backward = True
        self._enter(RETRY, t, "pad search %d/%d: not charging; docking again %+.0f mm along, %+.0f"
                    " mm beside" % (self.pad.index, len(self.pad.offsets), along * 1e3, lateral * 1e3))

    def _retry(self, t, error_type, why):
        if self.on_charger:
            self._charging(t, why)
            return
        self.off_tolerance = False
        self.backoff_x = None  # a retry goes back to the staging pose
        if self.retries >= self.config.max_retries:
            self._fail(error_type("%s after %d retries" % (why, self.retries)))
            return
        self.retries += 1
        self.backward = True
        self._enter(RETRY, t, "retry %d: %s" % (self.retries, why))

    def _enter(self, state, t, why):
        self.state, self.state_time, self.message = state, t, why
        self.unseen_since = None
        self.backward = self.backward and state in (STAGING, RETRY)
        self.next_plan_time = t + self.config.replan_period

    def _fail(self, error):
        if self.on_charger:
            self._charging(self.state_time, str(error))
            return
        self.state, self.error, self.message = FAILED, error, "%s: %s" % (error.code, error)

    def _charging(self, t, instead):
        """The charger is the truth: arrived and charging is a success, whatever else."""
        self._enter(CHARGING, t, "charging (the charger says so; instead of: %s)" % instead)

    def _backoff_x(self):
        """[m] base_link x beyond which a reverse leg may end: the staging pose's, or the pad
        search's back-off."""
        return self.dock.staging_pose().x if self.backoff_x is None else self.backoff_x

    # ---- helpers --------------------------------------------------------------------------
    def _predicted_ok(self, t, robot, share=None):
        """Predict the approach's end from ``robot``: within ``share`` of the tolerances?
        Starting an approach asks for plan_share, going on with one for approach_share."""
        c = self.config
        self.prediction = p = predict(c, self.dock, robot, self.point)
        self.next_plan_time = t + c.replan_period
        return p.reached and end_within_tolerance(c, p.lateral_error, p.heading_error,
                                                   c.plan_share if share is None else share)

    def _prediction_text(self):
        p = self.prediction
        return "predicted end %s %.1f mm %.2f deg" % ("reached" if p.reached else "not reached",
                                                       p.lateral_error * 1e3,
                                                       math.degrees(p.heading_error))

    def _drive(self, robot):
        """(v [m/s], w [rad/s]) of the moving state for base_link pose ``robot`` (station frame)."""
        c = self.config
        if self.state == APPROACH:
            distance = camera_errors(self.dock, robot, self.point)[2]
            return approach_command(c, self.dock, robot, approach_target(c, self.dock, self.point),
                                    distance, self.point)
        s = self.dock.staging_pose()
        # The law's target lies target_projection beyond the staging pose, in the direction of
        # travel. In reverse it moves along with the robot once past the staging pose, so that
        # the robot keeps converging onto the line until the approach is predicted to succeed.
        if self.backward:
            target = Pose2D(max(robot.x, self._backoff_x()) + c.target_projection, self.point.y,
                            s.yaw)
        else:
            target = Pose2D(s.x - c.target_projection, self.point.y, s.yaw)
        return smooth_command(c, robot, target, backward=self.backward,
                              view=None if self.backward else self.dock)

    def _tag_missing(self, t, robot, seen):
        """True once the tag should have been in view for tag_timeout without being seen."""
        c = self.config
        d, b = tag_view(self.dock, robot)
        expected = (abs(b) <= bearing_limit(c, self.dock, d)
                    and d > self.dock.docking_distance + c.blind_distance
                    and not self.backward)
        if seen or not expected:
            self.unseen_since = None
            return False
        if self.unseen_since is None:
            self.unseen_since = t
        return t - self.unseen_since > c.tag_timeout

    def _command(self, v, w, robot):
        nan = float("nan")
        lateral, heading, distance = (camera_errors(self.dock, robot, self.point) if robot
                                      else (nan, nan, nan))
        return Command(self.state, v, w, self.retries, lateral, heading, distance, self.error,
                       self.message)

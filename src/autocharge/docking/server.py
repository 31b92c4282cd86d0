"""Docking and undocking goals run one control cycle per camera frame.

``DockingTasks`` turns a goal (a dock id from the dock database, a time limit) into a ``Task``:
the goal's dock (a ``CameraTagDock``, the dock interface) and a controller built on that dock
with the interface ``update(t, measurement, odom_pose) -> autocharge.docking.types.Command``: the
smooth controller (``autocharge.docking.smooth``), the thesis's (``autocharge.docking.thesis``)
or the undocking (``autocharge.docking.undocking``). The controllers ask the dock for its
geometry (from the dock database: the docking and staging distances, the tag's size) and for
the charger's state; the task asks it for the measurement of each frame.

``DockingRunner`` owns the contract the lockstep simulation relies on: exactly one Command per
camera frame (``frame()``; a frame that comes again with the stamp of the last one, as a
lockstep simulation re-sends its start frame until answered, has been answered and gets none),
the active task's, or a stop when no goal is active (in state
``idle``, or in the final state of the task that ended last: a robot left charging still says
``charging``). A task ends in
its controller's final state; ``cancel()`` and a new goal end it at once with a stop. When the
frames stop for ``frame_timeout``, ``watchdog()`` ends it (FailedToDetectDock) with a stop:
no command is given between frames otherwise, so that each frame has exactly its one answer.
Two faults stop the robot between frames all the same: ``halt()`` (the frames are overdue,
``overdue()``, or their source is gone) gives one stop and keeps the task, which the next frame
resumes; time going back (a frame stamped before the task's last cycle, or the clock itself,
``jumped_back()``: a replayed bag restarted) ends the task (TimeJumpedBack) with a stop, as
its measurements and time limits belong to the old time line.

Every way a task ends is an ``Outcome`` with a code: ``none`` on success, else the ``code`` of
the typed failure (``autocharge.docking.smooth.DockingError`` and its subclasses, plus
``dock_not_in_db`` and ``cancelled`` here). The ROS layer maps codes to result constants.
"""
import dataclasses
import math
from typing import NamedTuple, Optional

from autocharge.config import ConfigError, check
from autocharge.geometry import all_finite, compose
from autocharge.docking.dock import CameraTagDock
from autocharge.docking.station_filter import station_in_odom
from autocharge.docking.smooth import SmoothDockingController, check_dock
from autocharge.docking.types import (CHARGING, DOCKED, FAILED, Command, DockingError,
                                      FailedToDetectDock)
from autocharge.docking.thesis import THESIS_STATES, ThesisDocking
from autocharge.docking import two_phase as thesis
from autocharge.docking import smooth
from autocharge.docking import undocking
from autocharge.docking.undocking import UNDOCKED, Undocking

IDLE = "idle"  # no task: before any goal and after a cancel
CONTROLLERS = ("thesis", "smooth")
SUCCESS_STATES = (DOCKED, CHARGING, UNDOCKED)
TASK_FINAL_STATES = SUCCESS_STATES + (FAILED,)

# what each controller state means to a client (the action feedback's state names)
FEEDBACK_STATES = {
    smooth.SEARCHING: "initial_perception", thesis.WAITING: "initial_perception",
    undocking.INITIAL_PERCEPTION: "initial_perception",
    smooth.STAGING: "controlling", smooth.APPROACH: "controlling",
    thesis.PHASE1: "controlling", thesis.PHASE2: "controlling",
    thesis.TAG_LOST: "controlling", undocking.UNDOCKING: "controlling",
    undocking.WAITING_FOR_CHARGE_END: "controlling",
    smooth.RETRY: "retry",
    smooth.WAITING_FOR_CHARGE: "wait_for_charge",
}

# every state docking_state's phase can have: idle and each core's, once, in this order
NODE_STATES = tuple(dict.fromkeys((IDLE,) + smooth.SMOOTH_STATES + THESIS_STATES
                                  + undocking.UNDOCKING_STATES))


def feedback_state(state):
    """The feedback state name of a controller state ("none" for final and unknown ones)."""
    return FEEDBACK_STATES.get(state, "none")


class DockNotInDatabase(DockingError):
    """The goal names a dock the database does not have."""
    code = "dock_not_in_db"


class TimeJumpedBack(FailedToDetectDock):
    """Time went back during a task (the clock or the frames' stamps): its measurements,
    filters and time limits are on a time line that is gone."""


class Cancelled(DockingError):
    """The goal was cancelled, or replaced by a new one."""
    code = "cancelled"


class Outcome(NamedTuple):
    success: bool
    code: str      # "none" on success, else the DockingError's code
    retries: int   # [-] approaches begun again
    message: str


def failure(error, retries=0):
    """The Outcome of a typed failure."""
    return Outcome(False, error.code, retries, "%s: %s" % (error.code, error))


def stop(state, message="", error=None):
    """A zero-velocity Command in ``state`` without estimates (``error``: the DockingError of a
    FAILED state)."""
    nan = math.nan
    return Command(state, 0.0, 0.0, 0, nan, nan, nan, error, message)


class Task:
    """One goal: ``kind`` "dock" or "undock", its ``dock`` (CameraTagDock) and ``controller``.
    ``outcome`` is set once it has ended; ``last`` is its last Command."""

    def __init__(self, kind, dock, controller):
        self.kind, self.dock, self.controller = kind, dock, controller
        dock.reset()             # each goal measures afresh
        self.start_time = None   # [s] first cycle
        self.last: Optional[Command] = None
        self.measurement = None  # the last cycle's TagMeasurement (None: the tag was not in it)
        self.odom_pose = None    # the last cycle's base_link Pose2D in odom
        self.outcome: Optional[Outcome] = None

    def update(self, t, tags, odom_pose, now_pose=None):
        """One cycle at the frame's stamp ``t`` [s]: the dock's measurement from the frame's
        ``tags`` (dict tag id -> TagObservation) with base_link's odom Pose2D at ``t`` (the
        exposure: the station is fused there), then the controller with base_link's odom Pose2D
        now (``now_pose``; None: the one at ``t``), so that odometry carries the robot from the
        exposure to now over the camera's latency."""
        if self.start_time is None:
            self.start_time = t
        self.odom_pose = odom_pose
        self.measurement = self.dock.refined_pose(t, tags, odom_pose)
        cmd = self.controller.update(t, self.measurement,
                                     odom_pose if now_pose is None else now_pose)
        self.last = cmd
        if cmd.state in TASK_FINAL_STATES:
            self.finish(Outcome(True, "none", cmd.retries, cmd.message) if cmd.error is None
                        else failure(cmd.error, cmd.retries))
        return cmd

    def finish(self, outcome):
        if self.outcome is None:
            self.outcome = outcome

    def station_in_odom(self):
        """The station's Pose2D in odom as this task knows it (None if it does not)."""
        f = getattr(self.controller, "filter", None)
        return getattr(self.controller, "station", None) or (f.pose if f is not None else None)

    def measured_station(self):
        """The station's Pose2D in odom from the last cycle's measurement alone, unfiltered
        (Nav2's dock_pose); None when the tag was not in that frame or the pose is not finite."""
        if self.measurement is None or self.odom_pose is None:
            return None
        pose = station_in_odom(self.measurement.distance_angle, self.odom_pose,
                               self.dock.camera_x)
        return pose if all_finite(tuple(pose)) else None

    def staging_in_odom(self):
        """base_link's Pose2D in odom at the dock's staging pose (facing the tag), on the
        station estimate of station_in_odom(); None without one (the thesis's controller keeps
        none: it steers on each measurement)."""
        station = self.station_in_odom()
        return None if station is None else compose(station, self.dock.staging_pose())


class DockingTasks:
    """Builds Tasks from goals. ``docks``: dict id -> autocharge.docking.database.Dock; ``controller``:
    "thesis" or "smooth"; the cores' configs; ``charging``: the ChargingSignal (None: none).
    Every dock is checked against the smooth controller's config here, once."""

    def __init__(self, docks, controller, smooth, thesis, thesis_task, undocking, extraction,
                 charging=None, corrections=None):
        if controller not in CONTROLLERS:
            raise ConfigError("parameter controller=%r must be one of %s"
                              % (controller, ", ".join(CONTROLLERS)))
        self.controller = controller
        self.thesis, self.thesis_task, self.undocking = thesis, thesis_task, undocking
        self.smooth = smooth
        self.docks = {i: CameraTagDock(d, extraction, charging, smooth.camera_x)
                      for i, d in docks.items()}
        try:
            for dock in self.docks.values():
                check_dock(smooth, dock)
        except ConfigError as e:
            raise ConfigError("dock database against the smooth controller: %s" % e)
        self.last_docked = None  # (dock id, station Pose2D in odom) of the last docking
        self.corrections = corrections  # PadCorrections learned where charging began (None: off)

    def _dock(self, dock_id):
        if dock_id not in self.docks:
            what = ("no dock %r in the database" % dock_id if dock_id
                    else "no dock id, and no docking to undock from")
            raise DockNotInDatabase("%s (known: %s)" % (what, ", ".join(sorted(self.docks))))
        return self.docks[dock_id]

    def dock(self, dock_id, max_time=0.0):
        """A docking Task to ``dock_id`` within ``max_time`` [s] (0: the configured limit).
        Raises DockNotInDatabase."""
        dock = self._dock(dock_id)
        limit = check("max_docking_time", max_time, 0.0)
        if self.corrections is not None:
            dock.correction = self.corrections.get(dock_id)
        if self.controller == "smooth":
            cfg = self.smooth
            if limit > 0.0:
                cfg = dataclasses.replace(cfg, time_limit=limit)
            return Task("dock", dock, SmoothDockingController(cfg, dock))
        task_cfg = self.thesis_task
        if limit > 0.0:
            task_cfg = dataclasses.replace(task_cfg, time_limit=limit)
        return Task("dock", dock, ThesisDocking(self.thesis, task_cfg, dock))

    def undock(self, dock_id="", max_time=0.0):
        """An undocking Task from ``dock_id`` (empty: the dock of the last docking, or the only
        one) within ``max_time`` [s] (0: the configured limit). Raises DockNotInDatabase."""
        last_id, station = self.last_docked or (None, None)
        if not dock_id:
            dock_id = last_id or (next(iter(self.docks)) if len(self.docks) == 1 else "")
        dock = self._dock(dock_id)
        limit = check("max_undocking_time", max_time, 0.0)
        cfg = (self.undocking if limit == 0.0
               else dataclasses.replace(self.undocking, undock_time_limit=limit))
        return Task("undock", dock, Undocking(self.smooth, dock, cfg,
                                              station if dock_id == last_id else None))

    def ended(self, task):
        """Remember where a successful docking left the station (the undocking's start)."""
        if task.kind == "dock" and task.outcome is not None and task.outcome.success:
            self.last_docked = (task.dock.id, task.station_in_odom())
            self._learn(task)
        elif task.kind == "undock" and task.outcome is not None and task.outcome.success:
            self.last_docked = None


    def _learn(self, task):
        """With corrections: remember the docking point at which charging began, relative to
        the dock's own (the correction plus the pad search's offset)."""
        point = getattr(task.controller, "point", None)
        if self.corrections is None or point is None or task.last.state != CHARGING:
            return
        learned = (round(point.x - task.dock.dock.distance_min, 4), round(point.y, 4))  # [m]
        if learned != self.corrections.get(task.dock.id):
            self.corrections.record(task.dock.id, *learned)


class DockingRunner:
    """Exactly one Command per camera frame (see the module docstring). ``frame_timeout`` [s]:
    without a frame for this long, ``watchdog()`` ends the task; ``frame_overdue`` [s] (None:
    never): without a frame for this long, ``overdue()`` stops the robot. ``ended(task)`` is
    called once for every task that ends."""

    def __init__(self, frame_timeout=2.0, ended=None, frame_overdue=None):
        self.frame_timeout = check("frame_timeout", frame_timeout, 0.0, low_open=True)
        self.frame_overdue = (None if frame_overdue is None
                              else check("frame_overdue", frame_overdue, 0.0, low_open=True))
        self.ended = ended if ended is not None else (lambda task: None)
        self.task: Optional[Task] = None
        self.cycled: Optional[Task] = None  # the task of the last Command given
        self.last_cycle = None        # [s] time of the last cycle (None: none yet)
        self.cycle_stamp = None       # [s] stamp of the active task's last cycle (None: none)
        self.last_frame = None        # [s] stamp of the last frame
        self.last_arrival = None      # [s] when it arrived (its stamp when not told)
        self.regular = False          # the last frame came within frame_overdue of the one before
        self.halted = False           # stopped between frames (halt()) since the last frame
        self.resting = stop(IDLE, "no goal")  # the stop answering frames without a task: the
        #                               last task's end state (and its error, when FAILED)
        self.skipped = 0              # [-] frames answered with a stop for want of an odom pose
        self.repeats = 0              # [-] frames that came again (not answered twice)

    def start(self, task, t=None):
        """Make ``task`` the active one, started at ``t`` [s] (None: the watchdog waits for a
        first frame). A task still running ends as cancelled: then the stop to publish at once
        is returned, else None."""
        cmd = self.cancel("replaced by a new %s goal" % task.kind)
        self.task, self.last_cycle, self.cycle_stamp = task, t, None
        return cmd

    def idle(self):
        """The stop answering a frame without a task."""
        return self.resting

    def cancel(self, why="cancelled"):
        """End the active task as cancelled. Returns the stop to publish at once, or None when
        no task was active."""
        return self._end(Cancelled(why), IDLE)

    def halt(self, why):
        """Stop between frames, keeping the task (the next frame resumes it): the stop to
        publish at once, or None when no task runs or it is already halted since the last
        frame."""
        if self.task is None or self.halted:
            return None
        self.halted = True
        state = self.task.last.state if self.task.last is not None else IDLE
        return stop(state, why)

    def overdue(self, t):
        """At time ``t`` [s]: the halt() stop when a task runs and no frame arrived for more
        than frame_overdue [s] after the last one, which itself came within frame_overdue of
        the one before (frames that were regular: a lockstep simulation's clock leaps at its
        start, between its first two frames); None otherwise. Arrival, not stamp: a camera's
        latency (its stamps at exposure) is no stall."""
        if (self.frame_overdue is None or not self.regular
                or t - self.last_arrival <= self.frame_overdue):
            return None
        return self.halt("no camera frame for %.2f s" % (t - self.last_arrival))

    def jumps_back(self, t):
        """True when a frame stamped ``t`` [s] lies before the active task's last cycle."""
        return self.task is not None and self.cycle_stamp is not None and t < self.cycle_stamp

    def jumped_back(self, why):
        """Time went back (``why`` says how): end the active task (TimeJumpedBack) and return
        the stop to publish at once; None when no task was active."""
        self.last_frame, self.regular = None, False
        return self._end(TimeJumpedBack("time jumped back: %s" % why), FAILED)

    def _end(self, error, resting):
        task, self.task, self.cycled = self.task, None, None
        self.resting = stop(resting, "no goal", error if resting == FAILED else None)
        self.cycle_stamp = None
        if task is None:
            return None
        retries = task.last.retries if task.last is not None else 0
        task.finish(failure(error, retries))
        self.ended(task)
        return self.resting._replace(message="%s: %s" % (error.code, error))

    def frame(self, t, tags, odom_pose, now_pose=None, arrival=None):
        """The Command answering one camera frame at stamp ``t`` [s] with ``tags`` (dict tag
        id -> TagObservation) and base_link's odom Pose2D at ``t`` (None: unknown, then a stop
        without a cycle) and now (``now_pose``, None: the one at ``t``; Task.update). None for the frame answered last, come again: one answer per frame
        (a second would be taken for the next frame's by a lockstep simulation). ``arrival``
        [s]: when the frame arrived (None: at ``t``), for overdue()."""
        if t == self.last_frame:
            self.repeats += 1
            return None
        self.cycled = None
        self.halted = False
        if self.jumps_back(t):
            cmd = self.jumped_back("frame at t=%.3f s after a cycle at t=%.3f s"
                                   % (t, self.cycle_stamp))
            self.last_frame = t
            return cmd
        self.regular = (self.frame_overdue is not None and self.last_frame is not None
                        and 0.0 <= t - self.last_frame <= self.frame_overdue)
        self.last_frame, self.last_arrival = t, t if arrival is None else max(t, arrival)
        if self.task is None:
            return self.idle()
        if odom_pose is None:
            self.skipped += 1
            state = self.task.last.state if self.task.last is not None else IDLE
            return stop(state, "no odometry pose at the frame's stamp")
        return self._cycle(t, tags, odom_pose, now_pose)

    def watchdog_due(self, t):
        """True when a task runs and no frame came for frame_timeout [s] (since its start)."""
        return (self.task is not None and self.last_cycle is not None
                and t - self.last_cycle >= self.frame_timeout)

    def watchdog(self, t):
        """When watchdog_due(t): end the task (FailedToDetectDock) and return the stop to
        publish; None otherwise."""
        if not self.watchdog_due(t):
            return None
        return self._end(FailedToDetectDock("no camera frame for %.1f s" % (t - self.last_cycle)),
                         FAILED)

    def _cycle(self, t, tags, odom_pose, now_pose=None):
        task = self.cycled = self.task
        self.last_cycle = self.cycle_stamp = t
        try:
            cmd = task.update(t, tags, odom_pose, now_pose)
        except ValueError as e:  # non-finite time or pose: stop, keep the task
            return stop(task.last.state if task.last is not None else IDLE, str(e))
        if task.outcome is not None:
            self.task, self.resting = None, stop(cmd.state, "no goal", cmd.error)
            self.ended(task)
        return cmd

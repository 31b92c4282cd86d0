"""The docking action's core: the dock interface (autocharge.docking.dock), the thesis
controller behind the action's interface (autocharge.docking.thesis), the undocking
(autocharge.docking.undocking), goals into tasks and the one-answer-per-frame runner
(autocharge.docking.server), against hand-computed values."""
import math
import pathlib

import numpy as np
import pytest
import yaml

from autocharge.docking import two_phase as thesis
from autocharge.docking import smooth as sd
from autocharge.docking import undocking as ud
from autocharge.docking.dock import CameraTagDock, ChargingSignal, TagObservation
from autocharge.docking.two_phase import DockingConfig
from autocharge.docking.server import (IDLE, DockingRunner, DockingTasks, DockNotInDatabase,
                                     feedback_state)
from autocharge.docking.database import Dock, load_docks
from autocharge.docking.measurement import DistanceAngle, ExtractionConfig
from autocharge.geometry import Pose2D, wrap_angle
from autocharge.docking.smooth import SmoothDockingConfig
from autocharge.docking.types import TagMeasurement
from autocharge.docking.thesis import ThesisDocking, ThesisTaskConfig
from autocharge.docking.undocking import Undocking, UndockingConfig

TOL = 1e-6  # [-] hand arithmetic to six digits
STATION = Dock()  # the default dock: tag 0, distance_min 0.25 m, staging 1.0 m
CAMERA_X = 0.04   # [m]


def tag_pose(x, y):
    """4x4 pose of a tag at (x, y) [m] in camera_link (x forward, y left) facing the camera: its
    x axis (right as seen facing it) along camera -y, y (up) along z, z (out of it) along -x."""
    t = np.eye(4)
    t[:3, :3] = [[0, 0, -1], [-1, 0, 0], [0, 1, 0]]
    t[:3, 3] = (x, y, 0.0)
    return t


def frame(x, y, tag_id=0, ambiguous=False):
    return {tag_id: TagObservation(tag_pose(x, y), ambiguous)}


def measurement(t, d, theta=0.0, epsilon=0.0, odom=Pose2D(0.0, 0.0, 0.0)):
    return TagMeasurement(t, DistanceAngle(d, theta, epsilon), odom)


# ---- the dock interface ---------------------------------------------------------------------
def test_charging_signal_none_true_stale_false():
    s = ChargingSignal(timeout=3.0)
    assert s.state(0.0) is None  # no battery state ever: no charging signal
    s.update(1.0, True)
    assert s.state(2.0) is True
    assert s.state(4.5) is False  # 3.5 s old > 3 s: a lost signal confirms nothing
    s.update(5.0, False)
    assert s.state(5.0) is False


def test_refined_pose_is_the_thesis_measurement_of_its_own_tag():
    dock = CameraTagDock(STATION, ExtractionConfig(), camera_x=CAMERA_X)
    odom = Pose2D(0.3, -0.2, 0.1)
    m = dock.refined_pose(7.0, frame(1.0, 0.2), odom)
    # d = hypot(1, 0.2) = 1.019804; epsilon = odom yaw 0.1 (thesis 4.2.1, initial orientation 0);
    # theta = epsilon + atan2(0.2, 1) = 0.1 + 0.197396 = 0.297396
    assert m.stamp == 7.0 and m.odom_pose == odom
    assert tuple(m.distance_angle) == pytest.approx((1.019804, 0.297396, 0.1), abs=TOL)
    assert dock.refined_pose(7.0, frame(1.0, 0.2, tag_id=3), odom) is None  # another dock's tag
    assert dock.refined_pose(7.0, frame(-1.0, 0.2), odom) is None          # behind the camera
    # an ambiguous rotation is kept where the orientation comes from odometry only
    assert dock.refined_pose(7.0, frame(1.0, 0.2, ambiguous=True), odom) is not None
    by_tag = CameraTagDock(STATION, ExtractionConfig(orientation_source="tag"))
    assert by_tag.refined_pose(7.0, frame(1.0, 0.2, ambiguous=True), odom) is None


def test_dock_geometry_from_the_database():
    dock = CameraTagDock(Dock(id="b", tag_id=4, tag_size=0.1, distance_min=0.3, staging_distance=1.2),
                         camera_x=CAMERA_X)
    assert dock.docking_pose() == pytest.approx((0.34, 0.0, math.pi), abs=TOL)
    assert dock.staging_pose() == pytest.approx((1.24, 0.0, math.pi), abs=TOL)
    # offset docking poses (a pad search): 12 mm back along the line, 24 mm to station -y
    assert dock.docking_point(0.012, -0.024) == pytest.approx((0.312, -0.024, math.pi), abs=TOL)
    assert dock.docking_pose(0.012, -0.024) == pytest.approx((0.352, -0.024, math.pi), abs=TOL)
    # a 0.1 m black square with its one-cell margin: 0.1 * 10 / 8 = 0.125 m picture, half 0.0625
    assert (dock.docking_distance, dock.staging_distance, dock.tag_half_width) == pytest.approx(
        (0.3, 1.2, 0.0625), abs=TOL)
    # arrived: the camera at or past the docking distance, wherever it is beside the line
    assert dock.is_docked(Pose2D(0.3399, 0.0, math.pi))
    assert dock.is_docked(Pose2D(0.339, 0.02, math.pi))
    assert not dock.is_docked(Pose2D(0.341, 0.0, math.pi))        # 1 mm short
    assert dock.is_docked(Pose2D(0.351, 0.0, math.pi), dock.docking_point(0.012))  # 1 mm past


def test_charging_is_read_from_the_signal():
    signal = ChargingSignal()
    dock = CameraTagDock(STATION, charging=signal)
    assert dock.is_charging(0.0) is None
    signal.update(1.0, True)
    assert dock.is_charging(1.5) is True
    assert CameraTagDock(STATION).is_charging(1.5) is None  # built without a signal


# ---- the thesis controller behind the action's interface -------------------------------------
def thesis_task(signal=None, **kw):
    return ThesisDocking(DockingConfig(), ThesisTaskConfig(**kw),
                         CameraTagDock(STATION, charging=signal))


def charging_at(c, signal, t, m, charging, *odom):
    """One cycle at ``t`` [s] (measurement ``m``, odom pose) after the charger said
    ``charging`` at ``t``."""
    signal.update(t, charging)
    return c.update(t, m, *odom)


def test_thesis_steps_and_holds_as_the_thesis_node():
    c = thesis_task()
    cmd = c.update(1.0, measurement(1.0, 2.0))
    # on the line, facing the tag: phase 2, V = 0.03 + 0.12 * 2/3 = 0.11 m/s, no twist
    assert (cmd.state, cmd.linear, cmd.angular) == (thesis.PHASE2, pytest.approx(0.11), 0.0)
    assert (cmd.lateral_error, cmd.distance_error) == pytest.approx((0.0, 1.75), abs=TOL)
    cmd = c.update(1.5, None)  # a frame without the tag within tag_timeout: the same command
    assert (cmd.state, cmd.linear) == (thesis.PHASE2, pytest.approx(0.11))
    cmd = c.update(2.2, None)  # 1.2 s > 1 s: tag_lost, stopped
    assert (cmd.state, cmd.linear, cmd.angular) == (thesis.TAG_LOST, 0.0, 0.0)
    cmd = c.update(7.1, None)  # 4.9 s in tag_lost (since 2.2 s): within detect_timeout 5 s
    assert cmd.state == thesis.TAG_LOST
    cmd = c.update(7.3, None)  # 5.1 s in tag_lost
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_detect_dock"
    assert (cmd.linear, cmd.angular) == (0.0, 0.0)


def test_thesis_without_any_tag_fails_to_detect():
    c = thesis_task(detect_timeout=2.0)
    assert c.update(0.0, None).state == thesis.WAITING
    assert c.update(2.0, None).state == thesis.WAITING
    cmd = c.update(2.1, None)
    assert cmd.state == sd.FAILED and isinstance(cmd.error, sd.FailedToDetectDock)


def test_thesis_docked_is_final_without_a_charging_signal():
    c = thesis_task()
    cmd = c.update(1.0, measurement(1.0, 0.2))  # d < d_min 0.25 m
    assert (cmd.state, cmd.linear, cmd.angular, cmd.error) == (thesis.DOCKED, 0.0, 0.0, None)


def test_thesis_waits_for_charge_then_charges_or_fails():
    s = ChargingSignal()
    c = thesis_task(s, wait_charge_timeout=5.0)
    assert charging_at(c, s, 1.0, measurement(1.0, 0.2), False).state == sd.WAITING_FOR_CHARGE
    assert charging_at(c, s, 3.0, None, False).state == sd.WAITING_FOR_CHARGE
    assert charging_at(c, s, 3.1, None, True).state == sd.CHARGING
    s = ChargingSignal()
    c = thesis_task(s, wait_charge_timeout=5.0)
    charging_at(c, s, 1.0, measurement(1.0, 0.2), False)
    assert charging_at(c, s, 6.0, None, False).state == sd.WAITING_FOR_CHARGE
    cmd = charging_at(c, s, 6.1, None, False)
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_charge"


def test_thesis_time_limit():
    c = thesis_task(time_limit=10.0)
    c.update(0.0, measurement(0.0, 2.0))
    assert c.update(10.0, measurement(10.0, 2.0)).state == thesis.PHASE2
    cmd = c.update(10.1, measurement(10.1, 2.0))
    assert cmd.state == sd.FAILED and cmd.error.code == "timeout" and cmd.linear == 0.0


# ---- undocking ------------------------------------------------------------------------------
CONTROL = SmoothDockingConfig()
NO_SIGNAL = CameraTagDock(STATION)  # the dock without a charging signal
DOCKED_AT = Pose2D(0.29, 0.0, math.pi)  # base_link docked (camera 0.25 m from the tag)
ORIGIN = Pose2D(0.0, 0.0, 0.0)          # the station's pose in odom (odom = station frame)


def test_undocking_reverses_along_the_line_and_stops_at_the_staging_pose():
    u = Undocking(CONTROL, NO_SIGNAL, station=ORIGIN)
    cmd = u.update(0.0, None, DOCKED_AT)
    # reversing = the law for the robot turned round: target 1.04 + 0.25 m on the line, r = 1.0 m
    # straight behind, v = v_max = 0.15 m/s (cap max(0.01, 1.0 * 0.75 m left) does not bite)
    assert (cmd.state, cmd.linear, cmd.angular) == (ud.UNDOCKING, pytest.approx(-0.15), pytest.approx(0.0))
    # 0.005 m before the staging line: v <= approach_gain * left = 0.005 -> v_creep 0.01 m/s
    cmd = u.update(5.0, None, Pose2D(1.035, 0.0, math.pi))
    assert cmd.linear == pytest.approx(-0.01)
    cmd = u.update(5.1, None, Pose2D(1.041, 0.0, math.pi))  # past it, no charging signal
    assert (cmd.state, cmd.linear, cmd.angular, cmd.error) == (ud.UNDOCKED, 0.0, 0.0, None)


def test_undocking_waits_for_the_charge_to_end():
    beyond = Pose2D(1.1, 0.0, math.pi)
    s = ChargingSignal()
    u = Undocking(CONTROL, CameraTagDock(STATION, charging=s),
                  UndockingConfig(charge_end_timeout=2.0), station=ORIGIN)
    assert charging_at(u, s, 0.0, None, True, beyond).state == ud.WAITING_FOR_CHARGE_END
    assert charging_at(u, s, 2.0, None, True, beyond).state == ud.WAITING_FOR_CHARGE_END
    assert charging_at(u, s, 2.1, None, False, beyond).state == ud.UNDOCKED
    s = ChargingSignal()
    u = Undocking(CONTROL, CameraTagDock(STATION, charging=s),
                  UndockingConfig(charge_end_timeout=2.0), station=ORIGIN)
    charging_at(u, s, 0.0, None, True, beyond)
    cmd = charging_at(u, s, 2.1, None, True, beyond)
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_control"


def test_undocking_measures_the_station_without_a_docking():
    u = Undocking(CONTROL, NO_SIGNAL)
    odom = Pose2D(0.0, 0.0, 0.0)  # robot at the odom origin facing the tag 0.25 m ahead
    for i in range(2):
        cmd = u.update(0.1 * i, measurement(0.1 * i, 0.25, odom=odom), odom)
        assert (cmd.state, cmd.linear) == (ud.INITIAL_PERCEPTION, 0.0)  # standing still
    cmd = u.update(0.2, measurement(0.2, 0.25, odom=odom), odom)  # the third: off it goes
    assert (cmd.state, cmd.linear) == (ud.UNDOCKING, pytest.approx(-0.15))
    # the station's frame lies 0.29 m ahead of base_link (0.25 m + camera_x), its x axis
    # pointing back at the robot
    assert tuple(u.station[:2]) == pytest.approx((0.29, 0.0), abs=TOL)
    assert abs(wrap_angle(u.station.yaw - math.pi)) < TOL


def test_undocking_fails_without_tag_or_in_time():
    u = Undocking(CONTROL, NO_SIGNAL)
    assert u.update(0.0, None, ORIGIN).state == ud.INITIAL_PERCEPTION
    cmd = u.update(1.6, None, ORIGIN)  # tag_timeout 1.5 s
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_detect_dock"
    u = Undocking(CONTROL, NO_SIGNAL, UndockingConfig(undock_time_limit=3.0), station=ORIGIN)
    u.update(0.0, None, DOCKED_AT)
    cmd = u.update(3.1, None, DOCKED_AT)
    assert cmd.state == sd.FAILED and cmd.error.code == "timeout" and cmd.linear == 0.0


# ---- goals into tasks -----------------------------------------------------------------------
def tasks(controller="smooth", docks=None, charging=None):
    docks = docks or {"station": STATION, "far": Dock(id="far", tag_id=5, distance_min=0.3,
                                                      staging_distance=1.5)}
    return DockingTasks(docks, controller, SmoothDockingConfig(), DockingConfig(),
                        ThesisTaskConfig(), UndockingConfig(), ExtractionConfig(), charging)


def test_goals_take_the_dock_from_the_database():
    t = tasks()
    task = t.dock("far", max_time=50.0)
    d = task.controller.dock
    assert isinstance(task.controller, sd.SmoothDockingController)
    assert d is task.dock  # the controller asks the goal's dock
    assert (d.docking_distance, d.staging_distance, task.controller.config.time_limit) == (
        0.3, 1.5, 50.0)
    assert t.dock("station").controller.config.time_limit == SmoothDockingConfig().time_limit
    with pytest.raises(DockNotInDatabase) as e:
        t.dock("nowhere")
    assert e.value.code == "dock_not_in_db"
    task = tasks("thesis").dock("far")
    assert isinstance(task.controller, ThesisDocking)
    assert task.controller.controller.config.distance_min == 0.3  # the one docking distance


def test_undock_goal_finds_its_dock():
    t = tasks(docks={"station": STATION})
    assert t.undock("").dock.id == "station"  # the only one
    assert t.undock("").controller.station is None  # no docking yet: it measures
    docked = t.dock("station")
    docked.controller.filter.pose = Pose2D(1.0, 2.0, 3.0)
    docked.finish(docked_outcome())
    t.ended(docked)
    task = t.undock("", max_time=12.0)
    assert tuple(task.controller.station) == (1.0, 2.0, 3.0)  # where the docking left it
    assert task.controller.config.undock_time_limit == 12.0
    with pytest.raises(DockNotInDatabase, match="no docking to undock from"):
        tasks().undock("")  # two docks, none docked at: which one?


def test_a_task_reports_the_measured_and_filtered_station_and_the_staging_pose():
    task = tasks().dock("station")  # smooth: the station filtered in odom
    cx = task.dock.camera_x
    assert (task.measured_station(), task.station_in_odom(), task.staging_in_odom()) == \
        (None, None, None)  # before a cycle
    task.update(0.0, frame(2.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    # the tag 2 m straight ahead of the camera, camera_x ahead of base_link at the odom origin:
    # the station at (2 + camera_x, 0) facing back (yaw pi); staging_distance 1 m + camera_x
    # in front of it, facing the tag: base_link at (1, 0), yaw 0
    for pose in (task.measured_station(), task.station_in_odom()):
        assert (pose.x, pose.y, abs(pose.yaw)) == pytest.approx((2.0 + cx, 0.0, math.pi), abs=TOL)
    s = task.staging_in_odom()
    assert (s.x, s.y, wrap_angle(s.yaw)) == pytest.approx((1.0, 0.0, 0.0), abs=TOL)
    task.update(0.1, {}, Pose2D(0.1, 0.0, 0.0))  # a frame without the tag: no measurement,
    assert task.measured_station() is None        # the filtered estimate stays
    assert task.station_in_odom().x == pytest.approx(2.0 + cx, abs=TOL)
    thesis_task = tasks("thesis").dock("station")
    thesis_task.update(0.0, frame(2.0, 0.0), Pose2D(0.0, 0.0, 0.0))
    assert thesis_task.measured_station().x == pytest.approx(2.0 + cx, abs=TOL)
    assert thesis_task.staging_in_odom() is None  # the thesis keeps no station estimate


def docked_outcome():
    from autocharge.docking.server import Outcome
    return Outcome(True, "none", 0, "docked")


def test_feedback_states():
    assert feedback_state(sd.SEARCHING) == "initial_perception"
    assert feedback_state(thesis.PHASE1) == "controlling"
    assert feedback_state(sd.RETRY) == "retry"
    assert feedback_state(sd.WAITING_FOR_CHARGE) == "wait_for_charge"
    assert feedback_state(sd.DOCKED) == "none"


def test_the_yaml_keys_are_the_configs_fields():
    config = pathlib.Path(__file__).resolve().parents[2] / "config"
    keys = set(yaml.safe_load((config / "docking.yaml").read_text()))
    fields = set()
    for cls in (DockingConfig, ThesisTaskConfig, UndockingConfig):
        fields |= set(vars(cls()))
    node = {"controller", "frame_timeout", "frame_overdue", "battery_timeout",
            "manage_detection", "learn_pad_offset", "pad_offsets_file",
            "reset_pad_offsets"}  # the ROS node's own keys
    # distance_min: each dock's, from the dock database
    assert keys == (fields | node) - {"distance_min"}
    assert "station" in load_docks(config / "docks.yaml")


# ---- one answer per frame -------------------------------------------------------------------
class Ended(list):
    def __call__(self, task):
        self.append(task)


def test_every_frame_gets_one_command_idle_running_and_ended():
    ended = Ended()
    runner = DockingRunner(frame_timeout=0.5, ended=ended)
    odom = Pose2D(-2.0, 0.0, 0.0)
    cmd = runner.frame(0.0, frame(2.0, 0.0), odom)
    assert (cmd.state, cmd.linear, cmd.angular) == (IDLE, 0.0, 0.0)  # no goal: a stop
    task = tasks("thesis").dock("station")
    assert runner.start(task, 0.0) is None  # nothing was running: nothing to stop
    cmd = runner.frame(0.1, frame(2.0, 0.0), odom)
    assert (cmd.state, cmd.linear) == (thesis.PHASE2, pytest.approx(0.11))
    cmd = runner.frame(0.2, frame(2.0, 0.0), None)  # no odometry pose: a stop, no cycle
    assert (cmd.state, cmd.linear, runner.skipped) == (thesis.PHASE2, 0.0, 1)
    cmd = runner.frame(0.3, frame(0.2, 0.0), odom)  # 0.2 m: docked, the task ends
    assert (cmd.state, cmd.linear) == (thesis.DOCKED, 0.0)
    assert task.outcome.success and task.outcome.code == "none" and ended == [task]
    cmd = runner.frame(0.4, frame(0.2, 0.0), odom)  # stopped, still saying where it ended
    assert (cmd.state, cmd.linear, runner.task, ended) == (thesis.DOCKED, 0.0, None, [task])
    runner.start(tasks("thesis").dock("station"), 0.5)
    runner.cancel()
    assert runner.frame(0.6, frame(0.2, 0.0), odom).state == IDLE  # a cancelled goal: idle


def test_a_frame_that_comes_again_is_answered_once():
    runner = DockingRunner(frame_timeout=0.5)
    task = tasks("thesis").dock("station")
    runner.start(task, 0.0)
    odom = Pose2D(-2.0, 0.0, 0.0)
    first = runner.frame(0.9, frame(2.0, 0.0), odom)  # a lockstep start frame ...
    assert first.state == thesis.PHASE2
    cycles = task.last
    assert runner.frame(0.9, frame(2.0, 0.0), odom) is None  # ... sent again: no second answer
    assert runner.repeats == 1 and task.last is cycles       # and no second control cycle
    assert runner.frame(1.0, frame(2.0, 0.0), odom).state == thesis.PHASE2  # the next frame


def test_a_failure_is_an_outcome_with_its_code():
    runner = DockingRunner()
    task = tasks("thesis").dock("station", max_time=1.0)
    runner.start(task, 0.0)
    runner.frame(0.0, frame(2.0, 0.0), ORIGIN)
    cmd = runner.frame(1.1, frame(2.0, 0.0), ORIGIN)
    assert cmd.linear == 0.0 and not task.outcome.success and task.outcome.code == "timeout"
    # the stops after it still name the failure (docking_state's error_code, which the
    # monitor's result reports)
    after = runner.frame(1.2, frame(2.0, 0.0), ORIGIN)
    assert after.error is not None and after.error.code == "timeout" and after.linear == 0.0


def test_cancel_and_a_new_goal_stop_at_once():
    ended = Ended()
    runner = DockingRunner(ended=ended)
    first = tasks("thesis").dock("station")
    runner.start(first, 0.0)
    runner.frame(0.1, frame(2.0, 0.0), ORIGIN)
    second = tasks("thesis").dock("station")
    cmd = runner.start(second, 0.2)
    assert (cmd.linear, cmd.angular) == (0.0, 0.0)
    assert first.outcome.code == "cancelled" and not first.outcome.success and ended == [first]
    cmd = runner.cancel("cancelled by the client")
    assert (cmd.linear, cmd.angular) == (0.0, 0.0) and second.outcome.code == "cancelled"
    assert runner.cancel() is None  # nothing left to cancel
    assert runner.frame(0.3, frame(2.0, 0.0), ORIGIN).state == IDLE


def test_watchdog_ends_the_goal_only_when_frames_stop():
    ended = Ended()
    runner = DockingRunner(frame_timeout=2.0, ended=ended)
    task = tasks("thesis").dock("station")
    runner.start(task)  # no start time: it waits for a first frame
    assert not runner.watchdog_due(100.0) and runner.watchdog(100.0) is None
    runner.frame(1.0, frame(2.0, 0.0), ORIGIN)
    assert runner.watchdog(2.9) is None and task.outcome is None  # 1.9 s: frames still due
    cmd = runner.watchdog(3.0)                                    # 2 s without a frame
    assert (cmd.state, cmd.linear, cmd.angular) == (sd.FAILED, 0.0, 0.0)
    assert task.outcome.code == "failed_to_detect_dock" and ended == [task]
    assert cmd.error.code == "failed_to_detect_dock"
    assert runner.watchdog(10.0) is None  # nothing runs any more
    assert runner.frame(11.0, frame(2.0, 0.0), ORIGIN).error.code == "failed_to_detect_dock"


def test_overdue_frames_stop_once_and_the_next_frame_resumes():
    runner = DockingRunner(frame_timeout=2.0, frame_overdue=0.25)
    task = tasks("thesis").dock("station")
    runner.start(task, 0.0)
    assert runner.frame(0.0, frame(2.0, 0.0), ORIGIN).linear > 0.0
    assert runner.overdue(0.3) is None                   # one frame: no rhythm to miss yet
    # (a lockstep simulation's clock leaps between its first two frames)
    assert runner.frame(1.0, frame(2.0, 0.0), ORIGIN).linear > 0.0
    assert runner.overdue(1.3) is None                   # that leap was no rhythm either
    runner.frame(1.1, frame(2.0, 0.0), ORIGIN)
    assert runner.overdue(1.35) is None                  # 0.25 s: not yet overdue
    cmd = runner.overdue(1.4)                            # 0.3 s without a frame: a stop
    assert (cmd.state, cmd.linear, cmd.angular) == (thesis.PHASE2, 0.0, 0.0)
    assert runner.overdue(1.5) is None and task.outcome is None  # once; the task goes on
    assert runner.frame(1.6, frame(2.0, 0.0), ORIGIN).linear > 0.0  # resumed
    assert runner.halt("the detector died").linear == 0.0
    assert runner.halt("again") is None
    runner.cancel()
    assert runner.overdue(10.0) is None and runner.halt("no task") is None
    assert DockingRunner().overdue(100.0) is None        # frame_overdue None: never


def test_time_going_back_ends_the_task_stopped():
    ended = Ended()
    runner = DockingRunner(ended=ended)
    task = tasks("thesis").dock("station")
    runner.start(task, 5.0)
    assert runner.frame(5.1, frame(2.0, 0.0), ORIGIN).linear > 0.0
    assert runner.frame(5.1, frame(2.0, 0.0), ORIGIN) is None  # the same stamp again: answered
    assert task.outcome is None                                # once, and no jump back
    assert runner.jumps_back(5.0) and not runner.jumps_back(5.2)
    cmd = runner.frame(1.0, frame(2.0, 0.0), ORIGIN)     # a bag restarted
    assert (cmd.state, cmd.linear, cmd.angular) == (sd.FAILED, 0.0, 0.0)
    assert task.outcome.code == "failed_to_detect_dock" and ended == [task]
    assert "time jumped back" in task.outcome.message
    assert runner.frame(1.1, frame(2.0, 0.0), ORIGIN).state == sd.FAILED  # idle, stopped
    second = tasks("thesis").dock("station")
    runner.start(second, 2.0)
    cmd = runner.jumped_back("the clock went from 2.0 s to 1.0 s")  # the clock, between frames
    assert cmd.linear == 0.0 and second.outcome.code == "failed_to_detect_dock"
    assert runner.jumped_back("nothing runs") is None


def test_a_frame_is_fused_at_its_stamp_and_controlled_from_now():
    # a latency: the frame was exposed at the odom origin, the robot is 0.1 m further on now
    task = tasks().dock("station")
    cx = task.dock.camera_x
    cmd = task.update(0.0, frame(2.0, 0.0), Pose2D(0.0, 0.0, 0.0), Pose2D(0.1, 0.0, 0.0))
    # the station from the frame with the odom pose at its stamp: 2 m + camera_x ahead
    station = task.station_in_odom()
    assert (station.x, station.y) == pytest.approx((2.0 + cx, 0.0), abs=TOL)
    # the controller from the pose now: camera 1.9 m from the tag, 1.65 m beyond the 0.25 m point
    assert cmd.distance_error == pytest.approx(1.65, abs=TOL)
    # without a pose now, the one at the stamp (as before): 1.75 m
    task = tasks().dock("station")
    assert task.update(0.0, frame(2.0, 0.0), Pose2D(0.0, 0.0, 0.0)).distance_error == \
        pytest.approx(1.75, abs=TOL)

"""The charger as feedback (autocharge.docking.pad_search and the smooth controller's use of
it): the search pattern, success on charging whatever the own estimate, the pad search's
back-off and offset docking points, its bound, and the learned per-dock correction. Driven by
hand with synthetic odometry (no ROS); expectations computed by hand."""
import math

import pytest

from autocharge.docking import smooth as sd
from autocharge.docking.database import Dock
from autocharge.docking.dock import CameraTagDock, ChargingSignal
from autocharge.docking.measurement import DistanceAngle
from autocharge.config import ConfigError
from autocharge.docking.pad_search import PadCorrections, PadSearch, cell_time, pattern
from autocharge.geometry import Pose2D, compose
from autocharge.docking.types import TagMeasurement

TOL = 1e-9  # [m] offsets are sums of the step: exact to rounding
# The robot starts at the odom origin, its camera 0.6 m in front of the tag on the line:
# base_link at station (0.64, 0, pi) with the URDF's camera_x 0.04 m; station in odom there too.
CAMERA_X = 0.04
STATION_IN_ODOM = Pose2D(0.64, 0.0, math.pi)
ORIGIN = Pose2D(0.0, 0.0, 0.0)
DOCKED = Pose2D(0.29, 0.0, math.pi)  # base_link docked: camera at 0.25 m on the line


def odom_for(station_pose):
    return compose(STATION_IN_ODOM, station_pose)


SIDEWAYS = dict(pad_search_step=0.012, pad_search_along_max=0.0)  # the sideways-only search


def controller(**kw):
    signal = ChargingSignal()
    dock = CameraTagDock(Dock(), charging=signal, camera_x=CAMERA_X)
    c = sd.SmoothDockingController(sd.SmoothDockingConfig(camera_x=CAMERA_X, **kw), dock)
    for k in range(3):  # three measurements on the line: a direct approach
        c.update(0.1 * k, TagMeasurement(0.1 * k, DistanceAngle(0.6, 0.0, 0.0), ORIGIN), ORIGIN)
    assert c.state == sd.APPROACH
    return c, signal


def cycle(c, signal, t, station_pose, charging):
    signal.update(t, charging)
    return c.update(t, None, odom_for(station_pose))


# ---- the pattern ----------------------------------------------------------------------------
def lateral(offsets):
    return flat((0.0, y) for y in offsets)


def flat(cells):
    """[along, lateral, along, ...] of a list of cells: pytest.approx compares flat lists."""
    return [v for cell in cells for v in cell]


def test_pattern_sideways_alternates_sides_up_to_the_largest_offset():
    # d = 12 mm up to 40 mm: 12, -12, 24, -24, 36, -36 (48 > 40)
    assert flat(pattern(0.012, 0.04)) == pytest.approx(
        lateral([0.012, -0.012, 0.024, -0.024, 0.036, -0.036]), abs=TOL)
    assert flat(pattern(0.02, 0.04)) == pytest.approx(lateral([0.02, -0.02, 0.04, -0.04]), abs=TOL)
    assert pattern(0.0, 0.04) == [] and pattern(0.05, 0.04) == []


def test_pattern_two_dimensional_ring_by_ring():
    # d = 15 mm, 15 mm along (1 step), 30 mm beside (2 steps): the 3 x 5 grid but its centre,
    # by the squared distance in steps: 1 (along first, + first), 2 (diagonals), 4, 5
    d = 0.015
    steps = [(1, 0), (-1, 0), (0, 1), (0, -1),
             (1, 1), (1, -1), (-1, 1), (-1, -1),
             (0, 2), (0, -2),
             (1, 2), (1, -2), (-1, 2), (-1, -2)]
    assert flat(pattern(d, 0.03, 0.015)) == pytest.approx(flat((i * d, j * d) for i, j in steps),
                                                          abs=TOL)
    # 14 mm up to 30 mm in each axis: 2 steps each (42 > 30), 5 x 5 - 1 = 24 cells, the
    # first ring (8 cells) before any at 28 mm, the corners (+-28, +-28) last
    cells = pattern(0.014, 0.03, 0.03)
    assert len(cells) == 24
    assert all(max(abs(a), abs(y)) == pytest.approx(0.014, abs=TOL) for a, y in cells[:8])
    assert flat(cells[-4:]) == pytest.approx(flat([(0.028, 0.028), (0.028, -0.028),
                                                   (-0.028, 0.028), (-0.028, -0.028)]), abs=TOL)


def test_cells_stop_when_the_time_left_cannot_fit_one():
    # prior 10 s a cell; the first one took 12 s (0 -> 12), the second 18 s (12 -> 30): a cell
    # is now 18 s; at 30 s with the deadline at 41 s (11 s left) none fits
    search = PadSearch([(0.01, 0.0), (-0.01, 0.0), (0.0, 0.01)], 10.0)
    assert search.next(0.0, 100.0) == (0.01, 0.0) and search.cell_time == 10.0
    assert search.next(12.0, 24.0) == (-0.01, 0.0)  # 12 s + a 12 s cell <= 24 s: just fits
    assert search.cell_time == 12.0
    assert search.next(30.0, 41.0) is None and search.cell_time == 18.0 and search.index == 2
    search.reset()
    assert (search.index, search.cell_time, search.offset) == (0, 10.0, (0.0, 0.0))
    assert PadSearch([(0.01, 0.0)], 10.0).next(0.0, 9.9) is None  # the prior alone: no fit


def test_a_cell_takes_the_wait_and_two_approaches_from_the_back_off():
    # the approach from 0.15 m back at most v_max 0.15 m/s: at least 1 s; twice plus 2 s wait
    c = sd.SmoothDockingController(sd.SmoothDockingConfig(camera_x=CAMERA_X),
                                   CameraTagDock(Dock(), camera_x=CAMERA_X))
    assert c.pad.prior == cell_time(c.config, c.dock)
    assert c.pad.prior >= 2.0 + 2.0 * 0.15 / 0.15


def test_the_nearest_docking_point_keeps_the_tag_in_the_image():
    # the tag picture (half edge 0.09375 m) fits while atan(0.09375 / d) < 30 deg - 0.07 rad,
    # d > 0.09375 / tan(0.4536) = 0.1918 m: distance_min 0.25 m less 50 mm fits, less 60 no
    dock = CameraTagDock(Dock(), camera_x=CAMERA_X)
    sd.SmoothDockingController(sd.SmoothDockingConfig(camera_x=CAMERA_X,
                                                      pad_search_along_max=0.05), dock)
    with pytest.raises(ConfigError, match="pad_search_along_max"):
        sd.SmoothDockingController(sd.SmoothDockingConfig(camera_x=CAMERA_X,
                                                          pad_search_along_max=0.06), dock)
    # no cell is nearer than distance_min - pad_search_along_max, whatever the step
    for step in (0.012, 0.015, 0.029):
        c = sd.SmoothDockingController(sd.SmoothDockingConfig(
            camera_x=CAMERA_X, pad_search_step=step, pad_search_along_max=0.03), dock)
        assert min(dock.docking_point(*o).x for o in c.pad.offsets) >= 0.25 - 0.03 - TOL


# ---- the charger is the truth ---------------------------------------------------------------
def test_arrived_out_of_tolerance_but_charging_is_a_success():
    c, signal = controller()
    # camera at the docking distance 10 mm off the line (tolerance 4 mm): before, a retry;
    # now it stops and asks the charger (arrival is one cycle, as within tolerance)
    off = Pose2D(0.29, 0.01, math.pi)
    assert cycle(c, signal, 0.3, off, True).state == sd.WAITING_FOR_CHARGE
    cmd = cycle(c, signal, 0.4, off, True)
    assert (cmd.state, cmd.error, cmd.retries) == (sd.CHARGING, None, 0)
    assert (cmd.linear, cmd.angular) == (0.0, 0.0)


def test_arrived_out_of_tolerance_waits_for_the_charger_before_it_searches():
    c, signal = controller()
    off = Pose2D(0.29, 0.01, math.pi)
    assert cycle(c, signal, 0.3, off, False).state == sd.WAITING_FOR_CHARGE
    assert cycle(c, signal, 2.3, off, False).state == sd.WAITING_FOR_CHARGE  # 2.0 s: not yet
    assert cycle(c, signal, 2.2 + 0.1, off, True).state == sd.CHARGING     # late, still a success


def test_the_time_limit_does_not_fail_a_robot_that_charges():
    c, signal = controller(time_limit=10.0)
    assert cycle(c, signal, 0.3, DOCKED, False).state == sd.WAITING_FOR_CHARGE
    cmd = cycle(c, signal, 10.2, DOCKED, True)  # beyond the limit, but on the charger
    assert cmd.state == sd.CHARGING and cmd.error is None


# ---- the pad search -------------------------------------------------------------------------
def test_not_charging_backs_off_and_docks_again_beside():
    c, signal = controller(**SIDEWAYS)
    assert cycle(c, signal, 0.3, DOCKED, False).state == sd.WAITING_FOR_CHARGE
    assert cycle(c, signal, 5.3, DOCKED, False).state == sd.WAITING_FOR_CHARGE  # 5.0 s: the wait
    cmd = cycle(c, signal, 5.4, DOCKED, False)
    # the first offset: 12 mm to station +y; backing off (reverse), no retry counted
    assert (cmd.state, cmd.retries) == (sd.RETRY, 0) and cmd.linear < 0.0
    assert tuple(c.point) == pytest.approx((0.25, 0.012, math.pi), abs=TOL)
    assert cmd.lateral_error == pytest.approx(-0.012, abs=TOL)  # against the new point
    # the back-off line: base_link 0.29 + 0.15 = 0.44 m; the tag is not needed in reverse
    assert cycle(c, signal, 6.0, Pose2D(0.43, 0.012, math.pi), False).state == sd.RETRY
    cmd = cycle(c, signal, 6.1, Pose2D(0.45, 0.012, math.pi), False)
    assert cmd.state == sd.APPROACH and cmd.linear > 0.0
    # arrived at the new point, not charging: after pad_search_wait 2 s the next, -12 mm
    at = Pose2D(0.29, 0.012, math.pi)
    assert cycle(c, signal, 7.0, at, False).state == sd.WAITING_FOR_CHARGE
    assert cycle(c, signal, 9.0, at, False).state == sd.WAITING_FOR_CHARGE
    assert cycle(c, signal, 9.1, at, False).state == sd.RETRY
    assert c.point.y == pytest.approx(-0.012, abs=TOL) and c.pad.index == 2


def test_the_search_is_bounded_then_fails_to_charge_stopped():
    c, signal = controller(pad_search_step=0.02, pad_search_max=0.02,  # offsets +20, -20 mm
                           pad_search_along_max=0.0)
    t = 0.3
    cycle(c, signal, t, DOCKED, False)
    t += 5.1
    for y in (0.02, -0.02):
        assert cycle(c, signal, t, DOCKED, False).state == sd.RETRY
        assert c.point.y == pytest.approx(y, abs=TOL)
        assert cycle(c, signal, t + 0.1, Pose2D(0.45, y, math.pi), False).state == sd.APPROACH
        assert cycle(c, signal, t + 0.2, Pose2D(0.29, y, math.pi), False).state == \
            sd.WAITING_FOR_CHARGE
        t += 0.2 + 2.1
    cmd = cycle(c, signal, t, Pose2D(0.29, -0.02, math.pi), False)
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_charge"
    assert (cmd.linear, cmd.angular) == (0.0, 0.0)


def test_charging_at_a_searched_point_is_a_success():
    c, signal = controller(**SIDEWAYS)
    cycle(c, signal, 0.3, DOCKED, False)
    cycle(c, signal, 5.4, DOCKED, False)
    cycle(c, signal, 6.1, Pose2D(0.45, 0.012, math.pi), False)
    assert cycle(c, signal, 7.0, Pose2D(0.29, 0.012, math.pi), True).state == \
        sd.WAITING_FOR_CHARGE
    cmd = cycle(c, signal, 7.1, Pose2D(0.29, 0.012, math.pi), True)
    assert cmd.state == sd.CHARGING and cmd.error is None and "+12 mm beside" in cmd.message


def test_the_first_cell_is_along_the_axis_away_from_the_tag():
    c, signal = controller()  # defaults: 24 mm steps, 30 mm along and beside (the 3 x 3 grid)
    cycle(c, signal, 0.3, DOCKED, False)
    cmd = cycle(c, signal, 5.4, DOCKED, False)
    # the docking point 24 mm farther from the tag: camera 0.274 m, base_link 0.314 m; the
    # back-off line 0.15 m beyond that, 0.464 m
    assert (cmd.state, cmd.retries) == (sd.RETRY, 0) and cmd.linear < 0.0
    assert tuple(c.point) == pytest.approx((0.274, 0.0, math.pi), abs=TOL)
    assert c.backoff_x == pytest.approx(0.464, abs=TOL)
    assert cycle(c, signal, 6.0, Pose2D(0.46, 0.0, math.pi), False).state == sd.RETRY
    assert cycle(c, signal, 6.1, Pose2D(0.47, 0.0, math.pi), False).state == sd.APPROACH
    # arrived where the camera is at 0.274 m (base_link 0.314): charging there
    assert cycle(c, signal, 7.0, Pose2D(0.314, 0.0, math.pi), True).state == \
        sd.WAITING_FOR_CHARGE
    cmd = cycle(c, signal, 7.1, Pose2D(0.314, 0.0, math.pi), True)
    assert cmd.state == sd.CHARGING and "+24 mm along, +0 mm beside" in cmd.message


def test_no_cell_is_started_that_cannot_end_within_the_time_limit():
    # time_limit 8 s: arrived at 0.3 s, not charging after the 5 s wait, 2.6 s are left; a cell
    # takes at least 4 s (test above): failed_to_charge at once, stopped, no cell tried
    c, signal = controller(time_limit=8.0)
    cycle(c, signal, 0.3, DOCKED, False)
    cmd = cycle(c, signal, 5.4, DOCKED, False)
    assert cmd.state == sd.FAILED and cmd.error.code == "failed_to_charge"
    assert (cmd.linear, cmd.angular, c.pad.index) == (0.0, 0.0, 0)
    assert "0 of 8 offsets (3 s left)" in cmd.message


def test_without_a_search_the_old_retry():
    c, signal = controller(pad_search_step=0.0, max_retries=1)
    cycle(c, signal, 0.3, DOCKED, False)
    cmd = cycle(c, signal, 5.4, DOCKED, False)
    assert (cmd.state, cmd.retries) == (sd.RETRY, 1) and c.point.y == 0.0


# ---- the learned correction -----------------------------------------------------------------
def test_corrections_are_stored_read_back_and_reset(tmp_path):
    path = str(tmp_path / "pad_offsets.yaml")
    p = PadCorrections(path)
    assert p.get("station") == (0.0, 0.0)
    p.record("station", 0.0, -0.024)
    assert PadCorrections(path).get("station") == (0.0, -0.024)
    p.reset()
    assert PadCorrections(path).get("station") == (0.0, 0.0)


def test_the_dock_aims_at_its_correction():
    dock = CameraTagDock(Dock(), camera_x=CAMERA_X)
    dock.correction = (0.0, -0.024)
    assert tuple(dock.docking_point()) == pytest.approx((0.25, -0.024, math.pi), abs=TOL)
    assert tuple(dock.docking_point(0.0, 0.012)) == pytest.approx((0.25, -0.012, math.pi), abs=TOL)
    assert tuple(dock.docking_pose()) == pytest.approx((0.29, -0.024, math.pi), abs=TOL)


def test_goals_learn_where_charging_began_and_start_there(tmp_path):
    from autocharge.docking.server import DockingTasks, Outcome
    from autocharge.docking.thesis import ThesisTaskConfig
    from autocharge.docking.two_phase import DockingConfig
    from autocharge.docking.undocking import UndockingConfig
    from autocharge.docking.measurement import ExtractionConfig
    learned = PadCorrections(str(tmp_path / "pad_offsets.yaml"))
    tasks = DockingTasks({"station": Dock()}, "smooth", sd.SmoothDockingConfig(), DockingConfig(),
                         ThesisTaskConfig(), UndockingConfig(), ExtractionConfig(), None, learned)
    task = tasks.dock("station")
    c = task.controller
    c.point = task.dock.docking_point(0.0, -0.024)  # as a pad search leaves it, charging there
    task.last = c._command(0.0, 0.0, None)._replace(state=sd.CHARGING)
    task.finish(Outcome(True, "none", 0, "charging -24 mm beside"))
    tasks.ended(task)
    assert PadCorrections(learned.path).get("station") == pytest.approx((0.0, -0.024), abs=TOL)
    # the next docking aims at it, and its pad search is around it
    task = tasks.dock("station")
    assert tuple(task.controller.point) == pytest.approx((0.25, -0.024, math.pi), abs=TOL)
    assert tuple(task.dock.docking_point(0.0, 0.012)) == pytest.approx((0.25, -0.012, math.pi),
                                                                       abs=TOL)

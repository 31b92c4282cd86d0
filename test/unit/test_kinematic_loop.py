"""The smooth docking controller in the kinematic closed loop (autocharge.bench.kinematic_loop): it docks
from representative starts of the issue-8 envelope (camera 0.6-3.5 m from the tag, up to 25 deg
off its perpendicular line, the tag in view with a 10 deg margin), where the thesis controller
fails near and off the line; and it fails with the right typed error when it must."""
import math

import numpy as np
import pytest

from autocharge.docking import smooth as sd
from autocharge.geometry import Pose2D, wrap_angle
from autocharge.bench.kinematic_loop import (KinematicConfig, KinematicWorld, pad_charger,
                                             run_docking, sample_starts, start_pose)
from autocharge.sim.reality import Reality
from autocharge.docking.thesis import ThesisDocking

LATERAL_TOLERANCE = 0.005              # [m] camera off the perpendicular line at the end
HEADING_TOLERANCE = math.radians(1.0)  # [rad]
DISTANCE_TOLERANCE = 0.01              # [m] camera from distance_min along the line (the
                                       #     charging pad allows 20 mm radially)
STOPPED = 1e-9                         # [m/s] speed at the end of a run
CLEARANCE_MIN = 0.0                    # [m] no part of the robot beyond the tag plane
DEG = math.radians(1.0)


def assert_docked(run):
    assert run.state == sd.DOCKED, run
    assert abs(run.lateral_error) <= LATERAL_TOLERANCE, run
    assert abs(run.heading_error) <= HEADING_TOLERANCE, run
    assert abs(run.distance_error) <= DISTANCE_TOLERANCE, run
    assert run.min_clearance > CLEARANCE_MIN, run
    assert run.speed < STOPPED, run
    # the field-of-view constraint: driving forwards, the tag never left the image
    assert run.frames_missed == 0, run


@pytest.mark.parametrize("distance, theta_deg, bearing_deg", [
    (3.5, 0, 0), (3.5, 25, 20), (3.5, 25, -20), (3.5, -25, 20), (2.0, -15, -10), (1.5, 10, -15),
    (0.6, 0, 0), (0.6, 0, 20),
    # near and far off the line, heading just keeping the tag in view: the thesis's weak spot
    (0.7, 25, 20), (0.7, -25, -20), (0.6, 25, -20), (1.0, -25, 20),
])
def test_docks_from_representative_starts(distance, theta_deg, bearing_deg):
    start = start_pose(distance, theta_deg * DEG, bearing_deg * DEG)
    assert_docked(run_docking(sd.SmoothDockingController(), start, seed=7))


def test_the_thesis_controller_fails_the_near_off_axis_start():
    # the baseline: same loop, same start, the two-phase controller ends far off the pad
    start = start_pose(0.7, 25 * DEG, 20 * DEG)
    run = run_docking(ThesisDocking(), start, seed=7)
    assert abs(run.lateral_error) > 10 * LATERAL_TOLERANCE or run.state != sd.DOCKED


def test_docks_from_seeded_starts_over_the_envelope():
    c = sd.SmoothDockingController()
    for i, start in enumerate(sample_starts(30, seed=11)):
        assert_docked(run_docking(c, start, seed=100 + i))


def test_docks_with_more_noise_latency_and_odometry_drift():
    sim = KinematicConfig(distance_noise=0.03, angle_noise=0.005, orientation_noise=0.01,
                          latency=0.2, odom_drift=0.02)
    c = sd.SmoothDockingController()
    for i, start in enumerate(sample_starts(10, seed=12)):
        assert_docked(run_docking(c, start, sim, seed=200 + i))


def test_searches_when_the_tag_is_not_in_view_at_the_start():
    # camera 1.5 m from the tag, the tag 120 deg to the right of the image centre
    run = run_docking(sd.SmoothDockingController(), start_pose(1.5, 10 * DEG, -120 * DEG), seed=3)
    assert run.states[0] == sd.SEARCHING
    assert_docked(run)


def test_no_tag_anywhere_fails_to_detect_the_dock_after_one_turn():
    sim = KinematicConfig(covered_after=0.0)
    cfg = sd.SmoothDockingConfig()
    start = start_pose(1.5, 0.0, 0.0)
    controller = sd.SmoothDockingController(cfg)
    run = run_docking(controller, start, sim, seed=3)
    assert run.state == sd.FAILED and run.error_code == "failed_to_detect_dock"
    assert run.states == [sd.SEARCHING, sd.FAILED] and run.speed < STOPPED
    # it turned the search angle (one turn), not more than one cycle beyond: 0.4 rad/s * 0.1 s
    assert controller.searched == pytest.approx(cfg.search_angle, abs=0.05)


def test_tag_covered_during_the_approach_stops_with_failed_to_detect_dock():
    sim = KinematicConfig(covered_after=5.0)
    run = run_docking(sd.SmoothDockingController(), start_pose(2.5, 0.0, 0.0), sim, seed=3)
    assert run.state == sd.FAILED and run.error_code == "failed_to_detect_dock"
    assert sd.APPROACH in run.states
    # covered at 5 s, tag_timeout 1.5 s, measurements 0.1 s late: the failure at about 6.5 s
    assert 6.3 <= run.time <= 6.9
    assert run.distance_error > 1.0 and run.speed < STOPPED  # stopped far from the station


def test_charges_when_the_charger_says_so():
    def on_pad(lateral, heading, distance):  # a pad with the 20 mm, 5 deg tolerances
        return math.hypot(lateral, distance) < 0.02 and abs(heading) < math.radians(5)
    run = run_docking(sd.SmoothDockingController(), start_pose(0.7, 25 * DEG, 20 * DEG), seed=5,
                      charging_at=on_pad)
    assert run.state == sd.CHARGING
    assert run.states[-3:] == [sd.APPROACH, sd.WAITING_FOR_CHARGE, sd.CHARGING]


def test_a_charger_that_starts_late_costs_one_pad_search_step():
    visits = []

    def second_visit(lateral, heading, distance):  # charges only from the second arrival on
        here = abs(distance) < 0.02
        if here and (not visits or not visits[-1]):
            visits.append(True)
        elif not here and visits and visits[-1]:
            visits.append(False)
        return here and len(visits) >= 3
    # sideways: this charger looks at the distance only (20 mm), an along cell leaves it
    cfg = sd.SmoothDockingConfig(wait_charge_timeout=2.0, pad_search_step=0.012,
                                 pad_search_along_max=0.0)
    c = sd.SmoothDockingController(cfg)
    run = run_docking(c, start_pose(1.5, 0.0, 0.0), seed=5, charging_at=second_visit)
    # backed off once, docked again 12 mm beside: charging there (no full retry counted)
    assert run.state == sd.CHARGING and run.retries == 0 and c.pad.index == 1
    assert sd.RETRY in run.states


def test_never_charging_fails_to_charge_after_max_retries():
    cfg = sd.SmoothDockingConfig(wait_charge_timeout=1.0, max_retries=1, pad_search_step=0.0)
    run = run_docking(sd.SmoothDockingController(cfg), start_pose(1.0, 0.0, 0.0), seed=5,
                      charging_at=lambda *errors: False)
    assert run.state == sd.FAILED and run.error_code == "failed_to_charge" and run.retries == 1


def test_never_charging_fails_to_charge_after_the_pad_search_stopped_and_clear():
    cfg = sd.SmoothDockingConfig(wait_charge_timeout=1.0, pad_search_step=0.012,
                                 pad_search_along_max=0.0)  # sideways only
    c = sd.SmoothDockingController(cfg)
    run = run_docking(c, start_pose(1.0, 0.0, 0.0), seed=5, charging_at=lambda *errors: False)
    assert run.state == sd.FAILED and run.error_code == "failed_to_charge"
    # the four offsets of 12 mm steps up to 30 mm, each one back-off and approach
    assert c.pad.index == 4 and run.states.count(sd.RETRY) == 4 and run.retries == 0
    assert run.speed < STOPPED and run.min_clearance > CLEARANCE_MIN
    assert run.time < 60.0  # [s] 1 + 4 dockings, bounded


# the robot's front (chassis, tyres) at most 0.01 m ahead of the camera, which docks no nearer
# than distance_min 0.25 m - pad_search_along_max 0.03 m; 5 mm for the creep's overshoot
NEAREST_FRONT = 0.25 - 0.03 - 0.01 - 0.005  # [m] smallest footprint x in the tag's frame


def test_never_charging_the_two_dimensional_search_ends_within_the_time_limit():
    time_limit = 120.0  # [s] the action's
    c = sd.SmoothDockingController(sd.SmoothDockingConfig(time_limit=time_limit,
                                                          pad_search_step=0.015))
    run = run_docking(c, start_pose(1.0, 0.0, 0.0), seed=5, charging_at=lambda *errors: False)
    # 15 mm steps: 24 cells of about 10 s do not fit: the search stops when the next one would not end in
    # time, with failed_to_charge (not a timeout), stopped, never nearer than the bound
    assert run.state == sd.FAILED and run.error_code == "failed_to_charge", run
    assert 8 <= c.pad.index < len(c.pad.offsets) and run.retries == 0
    assert run.time + c.pad.cell_time > time_limit and run.time <= time_limit
    assert run.speed < STOPPED and run.min_clearance > NEAREST_FRONT, run


@pytest.mark.parametrize("search, charges", [("sideways", False), ("2d", True)])
def test_a_distance_misjudged_by_the_lens_charges_with_the_search_along(search, charges):
    # the tag looks 8.8 % smaller (as through the barrel lens the camera_info lacks): the robot
    # stops where it measures 0.25 m, truly 0.25 * (1 - 0.088) = 0.228 m, 22 mm too near; the
    # tag 15 mm to station +y moves it 15 mm beside: sqrt(22^2 + 15^2) = 26.6 mm from the pad
    # centre (20 mm). Sideways steps of 12 mm leave it at >= 22 mm; one cell 24 mm out charges.
    sim = KinematicConfig(reality=Reality(tag_scale=-0.088, tag_y=0.015))
    cfg = (sd.SmoothDockingConfig(pad_search_step=0.012, pad_search_along_max=0.0)
           if search == "sideways" else sd.SmoothDockingConfig())
    for i, start in enumerate(sample_starts(3, seed=21)):
        c = sd.SmoothDockingController(cfg)
        run = run_docking(c, start, sim, seed=300 + i, charging_at=pad_charger())
        assert (run.state == sd.CHARGING) == charges, run
        assert run.speed < STOPPED and run.min_clearance > NEAREST_FRONT, run
        if charges:
            assert c.pad.offset == pytest.approx((0.024, 0.0), abs=1e-9) and run.time < 60.0, run


@pytest.mark.parametrize("mount_yaw_deg", [2.5, -2.5])
def test_a_camera_turned_on_its_mount_still_charges(mount_yaw_deg):
    # mount yaw 2.5 deg: the receiver ends about 21 mm beside the pad (tolerance 20 mm) and
    # the own estimate is out of tolerance; without the charger's feedback it failed every
    # time (failed_to_control after three retries). The pad search finds the pad.
    sim = KinematicConfig(reality=Reality(mount_yaw=math.radians(mount_yaw_deg)))
    c = sd.SmoothDockingController()
    for i, start in enumerate(sample_starts(3, seed=21)):
        run = run_docking(c, start, sim, seed=300 + i, charging_at=pad_charger())
        assert run.state == sd.CHARGING and run.error_code == "", run
        assert run.time < 60.0, run  # [s] sim time (today's ideal docking: about 25 s)
        assert run.speed < STOPPED and run.min_clearance > CLEARANCE_MIN, run


def test_the_ideal_world_never_searches():
    c = sd.SmoothDockingController()
    for i, start in enumerate(sample_starts(5, seed=21)):
        run = run_docking(c, start, KinematicConfig(reality=Reality()), seed=300 + i,
                          charging_at=pad_charger())
        assert run.state == sd.CHARGING and c.pad.index == 0 and sd.RETRY not in run.states


def test_the_loop_measures_the_distance_through_the_tag_scale():
    # a tag 10 % larger than the database's, 1 m straight ahead: it looks as one at 1 / 1.1 m
    sim = KinematicConfig(reality=Reality(tag_scale=0.1), distance_noise=0.0, angle_noise=0.0,
                          orientation_noise=0.0)
    w = KinematicWorld(sim, start_pose(1.0, 0.0, 0.0), np.random.default_rng(0))
    assert tuple(w.frame()) == pytest.approx((1.0 / 1.1, 0.0, 0.0), abs=1e-9)


def test_the_loop_measures_through_the_mount_yaw():
    # camera 1 m straight in front of the tag, facing it, turned 2 deg left on its mount: the
    # tag appears 2 deg to the right (bearing -2 deg); epsilon from odometry stays 0, so
    # theta = epsilon + bearing = -2 deg; the distance is unchanged (the turn is about the camera)
    sim = KinematicConfig(reality=Reality(mount_yaw=math.radians(2.0)), distance_noise=0.0,
                          angle_noise=0.0, orientation_noise=0.0)
    w = KinematicWorld(sim, start_pose(1.0, 0.0, 0.0), np.random.default_rng(0))
    d, theta, epsilon = w.frame()
    assert (d, math.degrees(theta), epsilon) == pytest.approx((1.0, -2.0, 0.0), abs=1e-9)
    # the tag 10 mm to station +y (the right of a robot facing it) on its station: from the
    # camera 1 m out on the pad's line it lies at bearing -atan(0.01 / 1), and so does theta
    sim = KinematicConfig(reality=Reality(tag_y=0.01), distance_noise=0.0, angle_noise=0.0,
                          orientation_noise=0.0)
    w = KinematicWorld(sim, start_pose(1.0, 0.0, 0.0), np.random.default_rng(0))
    d, theta, epsilon = w.frame()
    assert (d, theta, epsilon) == pytest.approx((math.hypot(1.0, 0.01), -math.atan(0.01), 0.0),
                                                abs=1e-9)


def test_time_limit_fails_with_timeout():
    cfg = sd.SmoothDockingConfig(time_limit=5.0)
    run = run_docking(sd.SmoothDockingController(cfg), start_pose(3.0, 0.0, 0.0), seed=5)
    assert run.state == sd.FAILED and run.error_code == "timeout"
    assert run.time == pytest.approx(5.1, abs=0.11)


# ---- the loop's own model --------------------------------------------------------------------
def world_at(distance, theta, bearing, **kwargs):
    return KinematicWorld(KinematicConfig(**kwargs), start_pose(distance, theta, bearing),
                          np.random.default_rng(0))


def test_tag_visibility_by_hand():
    # f = 320 / tan(30 deg) = 554.26 px. Head-on at 0.25 m the picture's half edge 0.09375 m
    # is 207.8 px high: inside 240 - 5 px. At 0.21 m it is 247.4 px: out of the image.
    assert world_at(0.25, 0.0, 0.0).tag_visible()
    assert not world_at(0.21, 0.0, 0.0).tag_visible()
    # 2 m away: the picture's far edge at bearing b + atan(0.09375 / 2) = b + 2.68 deg must stay
    # within atan(315 / 554.26) = 29.61 deg: b = 26.8 deg is in, b = 27.1 deg is out
    assert world_at(2.0, 0.0, math.radians(26.8)).tag_visible()
    assert not world_at(2.0, 0.0, math.radians(27.1)).tag_visible()
    # behind the tag plane, or covered: never
    assert not world_at(2.0, 0.0, 0.0, covered_after=0.0).tag_visible()


def test_measurement_without_noise_is_the_true_relation():
    w = world_at(1.2, 0.2, 0.1, distance_noise=0.0, angle_noise=0.0, orientation_noise=0.0)
    d, theta, epsilon = w.frame()
    assert (d, theta, epsilon) == pytest.approx((1.2, 0.2, 0.1), abs=1e-9)  # epsilon = theta - b


def test_wheels_ramp_at_the_acceleration_limit_and_odometry_follows():
    w = world_at(2.0, 0.0, 0.0)
    start = w.pose
    w.step(0.1, 0.0, 0.1)
    # both rims ramp 1 m/s^2 to 0.1 m/s in 0.1 s: 0.5 * 1 * 0.1^2 = 5 mm (Euler steps of 0.01 s:
    # 0.01 * (0.01 + 0.02 + ... + 0.1) = 5.5 mm)
    travelled = math.hypot(w.pose.x - start.x, w.pose.y - start.y)
    assert travelled == pytest.approx(0.0055, abs=1e-9)
    assert w.odom == pytest.approx(Pose2D(0.0055, 0.0, 0.0), abs=1e-9)
    assert wrap_angle(w.pose.yaw - start.yaw) == pytest.approx(0.0, abs=1e-12)

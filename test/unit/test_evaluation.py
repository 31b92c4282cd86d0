"""Judging a docking run from ground truth: outcomes and errors by hand."""
import math

import pytest

from autocharge.evaluation import (CONTACT, DOCKED, LEFT_ENVELOPE, TAG_LOST, TIME_LIMIT,
                                   DockEvaluator, EvaluationConfig, summary_line)

TOL = 1e-9


def ev(**kw):
    return DockEvaluator(EvaluationConfig(**kw))


def test_docked_errors_from_the_camera_pose():
    e = ev(distance_min=0.25)
    assert e.update(0.0, 2.0, 0.1, math.pi, 0.1, "phase1", False) is None
    # camera 0.26 m from the tag face, 4 mm to the tag's +x side, turned 0.01 rad clockwise
    out = e.update(30.0, 0.26, 0.004, math.pi - 0.01, 0.0, "docked", False)
    assert out.result == DOCKED and out.docked
    assert out.lateral_error == pytest.approx(0.004, abs=TOL)
    assert out.heading_error == pytest.approx(-0.01, abs=TOL)
    assert out.distance_error == pytest.approx(0.01, abs=TOL)
    assert out.time == pytest.approx(30.0, abs=TOL)
    assert out.path_length == pytest.approx(math.hypot(1.74, 0.096), abs=TOL)
    assert out.min_clearance == pytest.approx(0.26, abs=TOL)
    # the outcome is final
    assert e.update(31.0, 0.1, 0.0, 0.0, 0.0, "phase1", True) is out


def test_docked_waits_until_the_robot_has_stopped():
    e = ev(settle_speed=0.002)
    assert e.update(0.0, 0.24, 0.0, math.pi, 0.01, "docked", False) is None
    assert e.update(0.1, 0.239, 0.0, math.pi, 0.001, "docked", False).result == DOCKED


def test_contact_before_docking_fails():
    assert ev().update(0.0, 0.05, 0.0, math.pi, 0.1, "phase2", True).result == CONTACT


def test_tag_lost_for_longer_than_the_limit_fails():
    e = ev(tag_lost_limit=5.0)
    assert e.update(0.0, 2.0, 0.0, math.pi, 0.0, "tag_lost", False) is None
    assert e.update(4.9, 2.0, 0.0, math.pi, 0.0, "tag_lost", False) is None
    assert e.update(5.1, 2.0, 0.0, math.pi, 0.0, "tag_lost", False).result == TAG_LOST


def test_time_limit_and_envelope():
    e = ev(time_limit=10.0)
    e.update(0.0, 2.0, 0.0, math.pi, 0.1, "phase1", False)
    assert e.update(10.5, 2.0, 0.0, math.pi, 0.1, "phase1", False).result == TIME_LIMIT
    assert ev(envelope_radius=4.0).update(0.0, 3.5, 2.5, math.pi, 0.1, "phase1", False).result == LEFT_ENVELOPE


def test_summary_line_is_machine_readable():
    out = ev().update(0.0, 0.25, -0.0032, math.pi, 0.0, "docked", False)
    line = summary_line(out, 1.25)
    fields = dict(zip(line.split()[::2], line.split()[1::2]))
    assert fields["docked:"] == "yes"
    assert float(fields["lateral_error_mm:"]) == pytest.approx(-3.2, abs=0.05)
    assert float(fields["real_time_factor:"]) == pytest.approx(1.25, abs=0.005)

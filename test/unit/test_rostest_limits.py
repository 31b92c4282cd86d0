"""Every simulated rostest is bounded in sim time (a ``sim_budget`` parameter of its <test>)
and its wall-clock time-limit is only the backstop test/rostest/budget.py derives from that
budget, so that a loaded machine makes it slower, never fail (no roscore)."""
import glob
import os
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "test", "rostest"))
from budget import MIN_RTF, STARTUP, wall_limit  # noqa: E402

TESTS = sorted(glob.glob(os.path.join(ROOT, "test", "rostest", "*.test")))
SIMULATED = [t for t in TESTS if "sim_docking.launch" in open(t).read()]


def test_the_rule_by_hand():
    assert (STARTUP, MIN_RTF) == (120.0, 0.25)
    assert wall_limit(60.0) == pytest.approx(120.0 + 240.0)


def test_simulated_tests_are_found():
    assert len(SIMULATED) >= 15


@pytest.mark.parametrize("path", SIMULATED, ids=os.path.basename)
def test_a_simulated_test_has_a_budget_and_a_derived_limit(path):
    (test,) = ET.parse(path).getroot().iter("test")
    budgets = [p.get("value") for p in test.iter("param") if p.get("name") == "sim_budget"]
    assert budgets, "%s: no sim_budget param in its <test>" % os.path.basename(path)
    budget = float(budgets[0])
    assert budget > 0.0
    assert float(test.get("time-limit")) >= wall_limit(budget), \
        "%s: time-limit below %.0f s" % (os.path.basename(path), wall_limit(budget))

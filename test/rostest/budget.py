"""Time bounds of the simulated rostests: each scenario is bounded in sim time (its
``sim_budget`` [s], a parameter of its <test> in the .test file); the wall clock only bounds it
as a generous backstop, derived from the budget at the slowest real-time factor a machine is
expected to reach (MIN_RTF) plus the launch's start-up (STARTUP). The .test file's rostest
``time-limit`` is wall_limit(sim_budget) or more (test/unit/test_rostest_limits.py checks it).
A loaded machine only makes a scenario slower, never different: the simulation runs in lockstep.
"""
import time

import rospy

STARTUP = 120.0  # [s] wall clock for the launch's nodes to come up (a loaded 2-core machine)
MIN_RTF = 0.25   # [-] slowest real-time factor tolerated (idle 2-core machine: about 5)
POLL = 0.05      # [s] wall clock between two looks


def wall_limit(sim_budget):
    """[s] wall-clock backstop of a scenario bounded by ``sim_budget`` [s] of sim time."""
    return STARTUP + sim_budget / MIN_RTF


def sim_budget():
    """[s] the scenario's sim-time budget: the test node's private ``~sim_budget``."""
    return float(rospy.get_param("~sim_budget"))


def wait_sim(done, sim_seconds):
    """Wait until ``done()`` is true, at most ``sim_seconds`` [s] of sim time (and
    wall_limit(sim_seconds) of wall clock, for a clock that stands). Returns done()."""
    end_sim = rospy.get_time() + sim_seconds
    end_wall = time.monotonic() + wall_limit(sim_seconds)
    while not done():
        if rospy.is_shutdown() or rospy.get_time() > end_sim or time.monotonic() > end_wall:
            return done()
        time.sleep(POLL)
    return True

#!/usr/bin/env python3
"""rostest: one simulated docking from the start pose the .test file gives, judged by the
ground-truth monitor (dock_result): the robot charges on the station's pad (the simulated
charger's word, from ground truth), and the camera ends within the package's stated docking
accuracy."""
import json
import math
import sys
import unittest
from typing import NamedTuple

import rospy
import rostest
from std_msgs.msg import String

from budget import sim_budget, wait_sim

# Tolerances: each configuration's measured envelope (the worst end error over its runs of the
# .test files, as dock_monitor's result line gives it: 0.1 mm, 0.01 deg) times MARGIN. Well
# under tenfold, so a docking ten times worse than measured fails.
MARGIN = 3.0  # [-]


class Envelope(NamedTuple):
    lateral: float   # [m] worst |lateral error| of the camera at the docking point
    heading: float   # [rad] worst |heading error|
    distance: float  # [m] worst |distance error| along the tag's normal


ENVELOPES = {
    # the default smooth controller, ideal wheels, lockstep (the same figures every run, two
    # runs each): dock_straight -0.2 mm / -0.01 deg / -0.6 mm, dock_left -0.1 mm / -0.04 deg /
    # -1.2 mm, dock_right 0.0 mm / 0.06 deg / -1.1 mm. Tolerances 0.6 mm, 0.18 deg, 3.6 mm.
    "ideal": Envelope(0.0002, math.radians(0.06), 0.0012),
    # the smooth controller on the firmware chain under simavr (dock_firmware.test): real time,
    # the figures vary from run to run. Four runs: 2.6 mm / -0.94 deg / -1.4 mm, -2.4 / -0.67 /
    # -1.8, -4.3 / -1.05 / -2.3, -2.8 / -0.49 / -1.3, and docs/firmware_in_the_loop.md's two:
    # 1.9 / -0.23, -2.0 / -1.23 (lateral mm / heading deg). Tolerances 12.9 mm, 3.7 deg, 6.9 mm.
    "firmware": Envelope(0.0043, math.radians(1.23), 0.0023),
}
# which envelope: the <test>'s ~envelope parameter (dock_firmware.test: firmware)
DEFAULT_ENVELOPE = "ideal"


def tolerances():
    """(lateral [m], heading [rad], distance [m]) accepted for this run's configuration."""
    name = rospy.get_param("~envelope", DEFAULT_ENVELOPE)
    if name not in ENVELOPES:
        raise ValueError("~envelope %r: one of %s" % (name, ", ".join(sorted(ENVELOPES))))
    return Envelope(*(MARGIN * e for e in ENVELOPES[name]))


class DockingTest(unittest.TestCase):
    def test_docks(self):
        rospy.init_node("test_docking")
        got = []
        rospy.Subscriber("dock_result", String, got.append)
        # the monitor's own time_limit ends the run in sim time; the budget bounds the wait
        self.assertTrue(wait_sim(lambda: got, sim_budget()),
                        "no dock_result within %.0f s of sim time" % sim_budget())
        r = json.loads(got[0].data)
        rospy.loginfo("result: %s", r["summary"])
        tol = tolerances()
        self.assertEqual(r["result"], "charged", r["summary"])
        self.assertNotEqual(r["result"], "contact")
        self.assertGreater(r["min_clearance"], 0.0, "the camera passed the station's face")
        self.assertLess(abs(r["lateral_error"]), tol.lateral, r["summary"])
        self.assertLess(abs(r["heading_error"]), tol.heading, r["summary"])
        self.assertLess(abs(r["distance_error"]), tol.distance, r["summary"])
        self.assertTrue(math.isfinite(r["real_time_factor"]))


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_docking", DockingTest, sys.argv)

#!/usr/bin/env python3
"""rostest: one simulated docking from the start pose the .test file gives, judged by the
ground-truth monitor (dock_result): the robot charges on the station's pad (the simulated
charger's word, from ground truth), and the camera ends within the package's stated docking
accuracy."""
import json
import math
import sys
import unittest

import rospy
import rostest
from std_msgs.msg import String

from budget import sim_budget, wait_sim

LATERAL_TOL = 0.020    # [m] |lateral error| of the camera at the docking point
HEADING_TOL = 0.052    # [rad] |heading error| (3 deg): the last phase-1 corrections near the tag cost heading
DISTANCE_TOL = 0.030   # [m] |distance error| along the tag's normal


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
        self.assertEqual(r["result"], "charged", r["summary"])
        self.assertNotEqual(r["result"], "contact")
        self.assertGreater(r["min_clearance"], 0.0, "the camera passed the station's face")
        self.assertLess(abs(r["lateral_error"]), LATERAL_TOL, r["summary"])
        self.assertLess(abs(r["heading_error"]), HEADING_TOL, r["summary"])
        self.assertLess(abs(r["distance_error"]), DISTANCE_TOL, r["summary"])
        self.assertTrue(math.isfinite(r["real_time_factor"]))


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_docking", DockingTest, sys.argv)

#!/usr/bin/env python3
"""rostest: the docking action (dock_robot, undock_robot) of the docking node in the full
simulation. One scenario per .test file, chosen by ``~scenario``; each drives the real nodes
through the action's client side and judges from ground truth (ground_truth/odom,
ground_truth/charging) and from what the node commands (cmd_vel).

After every goal, whatever its end, the robot must be stopped: every cmd_vel after the result
zero, the true speed below STOP_SPEED / STOP_TURN_RATE a moment later.
"""
import math
import subprocess
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image
from std_msgs.msg import Bool

from autocharge.docking.database import load_docks
from autocharge.geometry import yaw_from_quaternion
from autocharge.robot_model import package_robot
from autocharge.msg import (DockAction, DockFeedback, DockGoal, DockResult, UndockAction,
                            UndockGoal, UndockResult)
from budget import STARTUP, sim_budget, wait_sim, wall_limit

GOAL_SIM = 120.0         # [s] sim time for a goal's result
SERVER_WAIT = STARTUP    # [s] wall clock for the action servers and ground truth to come up
STOP_SPEED = 0.005       # [m/s] true speed of a stopped robot (the charger's own threshold)
STOP_TURN_RATE = 0.02    # [rad/s] true turn rate of a stopped robot
SETTLE = 1.0             # [s] sim time after the result before the robot is judged stopped
IN_FLIGHT = 0.1          # [s] sim time (a camera period) after the result within which a cmd_vel
#                          sent before it may still arrive (another connection than the result's)
CANCEL_STOP = 0.5        # [s] sim time within which a cancel's zero cmd_vel must come
CAMERA_X = package_robot().camera_x     # [m] camera_link ahead of base_link (the URDF's)
STAGING_TOL = 0.03       # [m] camera distance from the tag after undocking, against staging_distance
PAD_TOL = 0.02           # [m] receiver on the pad: the simulated charger's radial tolerance
RECEIVER_X = package_robot().receiver[0]  # [m] charging_link in base_link (the URDF's, behind it)
COVER_DISTANCE = 1.2     # [m] estimated camera distance at which the tag gets covered
CANCEL_AFTER = 3.0       # [s] docking time after which the goal is cancelled
SEARCH_ANGLE = 1.5       # [rad] smooth/search_angle of no_tag.test
ANGLE_TOL = 0.15         # [rad] on the angle turned while searching


class Truth:
    """The latest ground truth, the cmd_vel and the charging flag, with sim times."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = None
        self.charging = None
        self.cmds = []  # (sim time [s] of arrival, Twist)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_odom, queue_size=1)
        rospy.Subscriber("ground_truth/charging", Bool, self.on_charging, queue_size=1)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, queue_size=100)

    def on_odom(self, msg):
        with self.lock:
            self.odom = msg

    def on_charging(self, msg):
        with self.lock:
            self.charging = msg.data

    def on_cmd(self, msg):
        with self.lock:
            self.cmds.append((rospy.get_time(), msg))

    def pose(self):
        """(x [m], y [m], yaw [rad]) of base_link in world."""
        with self.lock:
            p = self.odom.pose.pose
        q = p.orientation
        return p.position.x, p.position.y, yaw_from_quaternion((q.x, q.y, q.z, q.w))

    def speed(self):
        with self.lock:
            t = self.odom.twist.twist
        return math.hypot(t.linear.x, t.linear.y), abs(t.angular.z)

    def commands_since(self, t):
        """cmd_vel messages that arrived at or after sim time t [s]."""
        with self.lock:
            return [c for s, c in self.cmds if s >= t]


class CameraCover:
    """Relays camera/image_raw to camera/image_test; once ``cover()`` is called, every image
    goes out plain grey: the tag is covered (the detector sees no tag, the frames go on)."""

    def __init__(self):
        self.covered = False
        self.pub = rospy.Publisher("camera/image_test", Image, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("camera/image_raw", Image, self.on_image, queue_size=1, buff_size=2 ** 24,
                         tcp_nodelay=True)

    def cover(self):
        self.covered = True

    def on_image(self, msg):
        if self.covered:
            msg.data = b"\x80" * len(msg.data)
        self.pub.publish(msg)


def sleep_sim(seconds):
    wait_sim(lambda: False, seconds)


class DockActionTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_dock_action")
        self.scenario = rospy.get_param("~scenario")
        self.truth = Truth()
        self.cover = CameraCover() if self.scenario == "tag_covered" else None
        self.dock = actionlib.SimpleActionClient("dock_robot", DockAction)
        self.undock = actionlib.SimpleActionClient("undock_robot", UndockAction)
        for client in (self.dock, self.undock):
            self.assertTrue(client.wait_for_server(rospy.Duration(SERVER_WAIT)), "no action server")
        deadline = time.monotonic() + SERVER_WAIT
        while self.truth.odom is None and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertIsNotNone(self.truth.odom, "no ground truth")
        self.feedback = []

    def test_scenario(self):
        t0 = rospy.get_time()
        getattr(self, "scenario_" + self.scenario)()
        used = rospy.get_time() - t0
        self.assertLessEqual(used, sim_budget(), "the scenario took %.1f s of sim time" % used)

    # ---- helpers --------------------------------------------------------------------------
    def run_goal(self, client, goal, during=None):
        """Send ``goal``, call ``during(feedback)`` on each feedback, wait for the result."""
        self.feedback = []

        def on_feedback(fb):
            self.feedback.append(fb)
            if during is not None:
                during(fb)

        client.send_goal(goal, feedback_cb=on_feedback)
        self.assertTrue(client.wait_for_result(rospy.Duration(GOAL_SIM)), "no result in time")
        return client.get_state(), client.get_result()

    def assert_stopped(self):
        """Every cmd_vel that arrived a camera period after the result or later zero, and the
        robot still a moment later."""
        t = rospy.get_time()
        sleep_sim(SETTLE)
        cmds = self.truth.commands_since(t + IN_FLIGHT)
        self.assertTrue(cmds, "no cmd_vel answered the frames after the result")
        for c in cmds:
            self.assertEqual((c.linear.x, c.angular.z), (0.0, 0.0), "cmd_vel after the result")
        v, w = self.truth.speed()
        self.assertLess(v, STOP_SPEED, "robot still moving")
        self.assertLess(w, STOP_TURN_RATE, "robot still turning")

    def assert_failed(self, state, result, code):
        name = [n for n in dir(DockResult) if getattr(DockResult, n) == result.error_code]
        self.assertEqual(state, GoalStatus.ABORTED, result.error_msg)
        self.assertFalse(result.success)
        self.assertEqual(result.error_code, code, "%s: %s" % (name, result.error_msg))

    def camera_distance(self, dock):
        """[m] true camera distance from the dock's tag along its normal."""
        x, y, yaw = self.truth.pose()
        cx, cy = x + CAMERA_X * math.cos(yaw), y + CAMERA_X * math.sin(yaw)
        return math.cos(dock.yaw) * (cx - dock.x) + math.sin(dock.yaw) * (cy - dock.y)

    def assert_charged_at(self, dock, result):
        """Succeeded, the simulated charger says charging, the receiver on this dock's pad."""
        self.assertTrue(result.success, result.error_msg)
        self.assertEqual(result.error_code, DockResult.NONE)
        sleep_sim(SETTLE)
        self.assertTrue(self.truth.charging, "the charger does not report charging")
        x, y, yaw = self.truth.pose()
        px, py = dock.pad_in_world()
        rx, ry = x + RECEIVER_X * math.cos(yaw), y + RECEIVER_X * math.sin(yaw)
        self.assertLess(math.hypot(rx - px, ry - py), PAD_TOL, "receiver off %s's pad" % dock.id)

    # ---- scenarios ------------------------------------------------------------------------
    def scenario_success(self):
        state, result = self.run_goal(self.dock, DockGoal("station", 0.0))
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.error_msg)
        self.assert_charged_at(load_docks(rospy.get_param("~docks_file"))["station"], result)
        states = {fb.state for fb in self.feedback}
        self.assertTrue({DockFeedback.INITIAL_PERCEPTION, DockFeedback.CONTROLLING,
                         DockFeedback.WAIT_FOR_CHARGE} <= states, states)
        self.assert_stopped()

    def scenario_not_in_db(self):
        before = self.truth.pose()
        state, result = self.run_goal(self.dock, DockGoal("nowhere", 0.0))
        self.assert_failed(state, result, DockResult.DOCK_NOT_IN_DB)
        self.assertIn("nowhere", result.error_msg)
        self.assert_stopped()
        after = self.truth.pose()
        self.assertLess(math.hypot(after[0] - before[0], after[1] - before[1]), 1e-3, "it moved")

    def scenario_no_tag(self):
        yaw0 = self.truth.pose()[2]
        state, result = self.run_goal(self.dock, DockGoal("station", 0.0))
        self.assert_failed(state, result, DockResult.FAILED_TO_DETECT_DOCK)
        self.assert_stopped()
        turned = abs(math.atan2(math.sin(self.truth.pose()[2] - yaw0),
                                math.cos(self.truth.pose()[2] - yaw0)))
        self.assertAlmostEqual(turned, SEARCH_ANGLE, delta=ANGLE_TOL, msg="it did not search")

    def scenario_tag_covered(self):
        def during(fb):
            if fb.phase == "approach" and fb.distance < COVER_DISTANCE and not self.cover.covered:
                rospy.loginfo("test: tag covered at %.2f m", fb.distance)
                self.cover.cover()
        state, result = self.run_goal(self.dock, DockGoal("station", 0.0), during)
        self.assertTrue(self.cover.covered, "never covered")
        self.assert_failed(state, result, DockResult.FAILED_TO_DETECT_DOCK)
        self.assertIn("not seen", result.error_msg)
        self.assert_stopped()

    def scenario_unreachable(self):
        state, result = self.run_goal(self.dock, DockGoal("station", 0.0))
        self.assert_failed(state, result, DockResult.FAILED_TO_CONTROL)
        self.assertEqual(result.num_retries, 0)
        self.assert_stopped()

    def scenario_timeout(self):
        state, result = self.run_goal(self.dock, DockGoal("station", 4.0))
        self.assert_failed(state, result, DockResult.TIMEOUT)
        self.assert_stopped()

    def scenario_cancel(self):
        sent = {}

        def during(fb):
            if fb.docking_time > CANCEL_AFTER and "sim" not in sent:
                self.assertGreater(self.truth.speed()[0], STOP_SPEED, "not moving before the cancel")
                with self.truth.lock:
                    sent["sim"], sent["mark"] = rospy.get_time(), len(self.truth.cmds)
                self.dock.cancel_goal()
        state, result = self.run_goal(self.dock, DockGoal("station", 0.0), during)
        self.assertEqual(state, GoalStatus.PREEMPTED)
        self.assertEqual(result.error_code, DockResult.CANCELLED, result.error_msg)
        # a command decided before the cancel reached the node may still be on its way: the
        # stop must come within CANCEL_STOP, and nothing but stops after it
        after = self.truth.cmds[sent["mark"]:]
        stops = [k for k, (t, c) in enumerate(after) if (c.linear.x, c.angular.z) == (0.0, 0.0)]
        self.assertTrue(stops, "no stop after the cancel")
        self.assertLess(after[stops[0]][0] - sent["sim"], CANCEL_STOP, "the stop came late")
        for t, c in after[stops[0]:]:
            self.assertEqual((c.linear.x, c.angular.z), (0.0, 0.0), "a command moves after the stop")
        self.assert_stopped()

    def scenario_undock(self):
        dock = load_docks(rospy.get_param("~docks_file"))["station"]
        wait_sim(lambda: self.truth.charging, SETTLE * 5)  # it starts on the pad
        self.assertTrue(self.truth.charging, "not charging at the start")
        state, result = self.run_goal(self.undock, UndockGoal("", 0.0))
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.error_msg)
        self.assertEqual(result.error_code, UndockResult.NONE)
        self.assert_stopped()
        self.assertAlmostEqual(self.camera_distance(dock), dock.staging_distance, delta=STAGING_TOL)
        self.assertFalse(self.truth.charging, "still charging")

    def scenario_command(self):
        """The dock command: a bad id fails with its code, undocking succeeds."""
        run = subprocess.run(["rosrun", "autocharge", "dock", "--id", "nowhere"],
                             timeout=wall_limit(GOAL_SIM),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(run.returncode, 1, run.stdout)
        self.assertIn("DOCK_NOT_IN_DB (901)", run.stdout)
        run = subprocess.run(["rosrun", "autocharge", "dock", "--undock", "--max-time", "30"],
                             timeout=wall_limit(GOAL_SIM), stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT,
                             text=True)
        self.assertEqual(run.returncode, 0, run.stdout)
        self.assertIn("undocking", run.stdout)  # the feedback's state names
        self.assertIn("succeeded, error_code NONE (0)", run.stdout)
        self.assert_stopped()

    def scenario_two_stations(self):
        docks = load_docks(rospy.get_param("~docks_file"))
        self.assertEqual(sorted(docks), ["station", "station_b"])
        for dock_id in ("station_b", "station"):
            state, result = self.run_goal(self.dock, DockGoal(dock_id, 0.0))
            self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (dock_id, result.error_msg))
            self.assert_charged_at(docks[dock_id], result)
            self.assert_stopped()
            state, result = self.run_goal(self.undock, UndockGoal("", 0.0))
            self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (dock_id, result.error_msg))
            self.assertAlmostEqual(self.camera_distance(docks[dock_id]),
                                   docks[dock_id].staging_distance, delta=STAGING_TOL)

if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_dock_action", DockActionTest, sys.argv)

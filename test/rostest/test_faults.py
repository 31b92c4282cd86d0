#!/usr/bin/env python3
"""rostest: faults injected during a simulated docking (issue 15). One scenario per .test file,
chosen by ``~scenario``; each sends a dock_robot goal, reaches its fault on purpose once the
approach is under way (fault_injection.py's relays, or a SIGKILL), and asserts

(a) the robot ends stopped by ground truth (ground_truth/odom: speed < STOP_SPEED, turn rate
    < STOP_TURN_RATE; the wheels' speeds in joint_states below STOP_SPEED at the rim; every
    cmd_vel after the end zero), within the scenario's bound in sim time,
(b) nothing crashed: every node that should survive answers the master's ping (a killed node
    stays registered: its ping fails),
(c) the log names the fault: a WARN (or worse) on /rosout from the node that saw it.

Every bound and every wait is in sim time (the bridge's lockstep clock; test/rostest/budget.py):
the scenario's whole sim time is within its ``sim_budget``, and the wall clock is only the
backstop derived from it (and the start-up's STARTUP).
"""
import math
import os
import signal
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus, GoalStatusArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState

from autocharge.docking.database import load_docks
from autocharge.geometry import yaw_from_quaternion
from autocharge.msg import AlvarMarkers, DockAction, DockGoal, DockResult
from autocharge.robot_model import package_robot

from budget import STARTUP, sim_budget, wait_sim
from nodes import node_pid
from fault_injection import BAD_ENCODING, BAD_SIZE, CameraRelay, ClockRelay

SERVER_WAIT = STARTUP    # [s] wall clock for the action server and ground truth to come up
EVENT_SIM = 10.0         # [s] sim time for an awaited event (a stop, a log line)
STOP_SPEED = 0.005       # [m/s] true speed of a stopped robot (the charger's own threshold)
STOP_TURN_RATE = 0.02    # [rad/s] true turn rate of a stopped robot
SETTLE = 1.0             # [s] sim time after the end before the robot is judged stopped
TRIGGER_DISTANCE = 1.5   # [m] estimated camera distance in the approach at which the fault comes
CAMERA_PERIOD = 0.1      # [s] sim time between camera frames (config/sim.yaml camera_rate 10 Hz)
CMD_TIMEOUT = 0.5        # [s] sim time: the bridge stops the wheels without cmd_vel (sim.yaml)
FRAME_OVERDUE = 0.25     # [s] sim time: the docking node stops without frames (docking.yaml)
WHEEL_ACCEL = 1.0        # [m/s^2] the wheels' rim acceleration limit (sim.yaml)
TRUTH_STEP = 0.05        # [s] sim time between ground-truth messages (update_rate 20 Hz)
CLOCK_LAG = 0.1          # [s] sim time the test's clock may lag the bridge's (two /clock ticks:
#                          between two frames the bridge sends them within milliseconds)
TIME_EPS = 1e-6          # [s] rounding of a difference of two sim times (7.9 - 7.8 > 0.1)
STALL = 2.0              # [s] sim time the camera stalls
JUMP = 5.0               # [s] the clock set back by this
BAD_FRAMES = 4           # frames spoilt: wrong size and wrong encoding, alternately
BAD_INFOS = 5            # camera_infos with zeros in K
STATUS_BEATS = 3         # dock_robot/status messages at least in SETTLE (5 Hz: 5, latched: +1)
PAD_TOL = 0.02           # [m] receiver on the pad: the simulated charger's radial tolerance
ROBOT = package_robot()
# the nodes of sim_docking.launch (dock_on_start false, no recording) that must stay up
NODES = ("/pybullet_bridge", "/robot_state_publisher", "/station_state_publisher",
         "/tag_detector", "/docking", "/dock_monitor")
FAILURE_CODES = (DockResult.FAILED_TO_DETECT_DOCK, DockResult.FAILED_TO_CONTROL,
                 DockResult.FAILED_TO_CHARGE, DockResult.TIMEOUT)


class Recorder:
    """The latest ground truth, the cmd_vel, the wheels, the log and the markers, with sim
    times [s] (ground truth by its stamp, the rest by arrival)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom, self.joints = None, None
        self.truth = []    # (stamp [s], v [m/s], |w| [rad/s], max rim speed [m/s])
        self.cmds = []     # (sim time of arrival [s], Twist), in the order of arrival
        self.logs = []     # rosgraph_msgs/Log
        self.markers = []  # stamps [s] of ar_pose_marker
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_odom, queue_size=10)
        rospy.Subscriber("joint_states", JointState, self.on_joints, queue_size=10)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, queue_size=100)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=1000)
        rospy.Subscriber("ar_pose_marker", AlvarMarkers, self.on_markers, queue_size=100)

    def on_odom(self, msg):
        t = msg.twist.twist
        with self.lock:
            self.odom = msg
            self.truth.append((msg.header.stamp.to_sec(), math.hypot(t.linear.x, t.linear.y),
                               abs(t.angular.z), self.rim_speed()))

    def on_joints(self, msg):
        with self.lock:
            self.joints = msg

    def on_cmd(self, msg):
        with self.lock:
            self.cmds.append((rospy.get_time(), msg))

    def on_log(self, msg):
        with self.lock:
            self.logs.append(msg)

    def on_markers(self, msg):
        with self.lock:
            self.markers.append(msg.header.stamp.to_sec())

    def rim_speed(self):
        """[m/s] the faster wheel's rim speed (lock held; inf before joint_states)."""
        if self.joints is None:
            return math.inf
        return max(abs(w) for w in self.joints.velocity) * ROBOT.wheel_radius

    def speed(self):
        with self.lock:
            t = self.odom.twist.twist
        return math.hypot(t.linear.x, t.linear.y), abs(t.angular.z)

    def pose(self):
        with self.lock:
            p = self.odom.pose.pose
        q = p.orientation
        return p.position.x, p.position.y, yaw_from_quaternion((q.x, q.y, q.z, q.w))

    def stopped_at(self, after):
        """Stamp [s] of the first ground truth after sim time ``after`` with the robot
        stopped (speed, turn rate and rims), waiting for it EVENT_SIM of sim time; None if it
        never came."""
        def first():
            with self.lock:
                for t, v, w, rim in self.truth:
                    if t >= after and v < STOP_SPEED and w < STOP_TURN_RATE and rim < STOP_SPEED:
                        return t
            return None
        wait_sim(lambda: first() is not None, EVENT_SIM)
        return first()

    def moving_after(self, start, end):
        """Ground truth samples in [start, end] [s] with the robot moving."""
        with self.lock:
            return [(t, v, w) for t, v, w, _ in self.truth
                    if start <= t <= end and (v >= STOP_SPEED or w >= STOP_TURN_RATE)]

    def warning(self, node, *words, wait=EVENT_SIM):
        """The first WARN or worse of ``node`` naming all ``words``, waiting for it ``wait``
        [s] of sim time; None if it never came."""
        def first():
            with self.lock:
                for m in self.logs:
                    if m.name == node and m.level >= Log.WARN and all(w in m.msg for w in words):
                        return m
            return None
        wait_sim(lambda: first() is not None, wait)
        return first()

    def mark(self):
        """A mark of now in the cmd_vel record, for commands_since."""
        with self.lock:
            return len(self.cmds)

    def commands_since(self, mark):
        """(sim time of arrival [s], Twist) of the cmd_vel that arrived after ``mark``."""
        with self.lock:
            return self.cmds[mark:]


def sleep_sim(seconds):
    wait_sim(lambda: False, seconds)


class FaultTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_faults")
        self.scenario = rospy.get_param("~scenario")
        self.clock = ClockRelay() if self.scenario == "clock_jump" else None
        self.camera = CameraRelay()
        self.rec = Recorder()
        self.dock = actionlib.SimpleActionClient("dock_robot", DockAction)
        self.assertTrue(self.dock.wait_for_server(rospy.Duration(SERVER_WAIT)), "no action server")
        deadline = time.monotonic() + SERVER_WAIT  # start-up: wall clock (sim time may stand)
        while self.rec.odom is None and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertIsNotNone(self.rec.odom, "no ground truth")
        self.pids = {n: node_pid(n) for n in NODES}
        self.assertTrue(all(self.pids.values()), self.pids)

    def test_scenario(self):
        self.t0 = self.sim_time()
        getattr(self, "scenario_" + self.scenario)()
        used = self.sim_time() - self.t0
        report("%s: %.1f s of sim time, budget %.0f s" % (self.scenario, used, sim_budget()))
        self.assertLessEqual(used, sim_budget(), "the scenario took %.1f s of sim time" % used)

    def sim_time(self):
        """[s] the bridge's sim time (the clock the nodes see, before any jump set it back)."""
        return self.clock.bridge_time() if self.clock else rospy.get_time()

    def left(self):
        """[s] sim time left of the scenario's budget (the bound of its long waits)."""
        return max(0.0, sim_budget() - (self.sim_time() - self.t0))

    # ---- helpers --------------------------------------------------------------------------
    def start_goal(self, inject):
        """Send the dock goal; ``inject()`` once the approach is TRIGGER_DISTANCE from the tag.
        Returns an Event set after the injection."""
        done = threading.Event()

        def on_feedback(fb):
            if not done.is_set() and fb.phase == "approach" and fb.distance < TRIGGER_DISTANCE:
                rospy.loginfo("test: %s at %.2f m, t=%.3f s", self.scenario, fb.distance,
                              rospy.get_time())
                inject()
                done.set()

        self.dock.send_goal(DockGoal("station", 0.0), feedback_cb=on_feedback)
        self.assertTrue(wait_sim(done.is_set, self.left()),
                        "the approach never came within %.1f m" % TRIGGER_DISTANCE)
        return done

    def result(self):
        left = self.left()
        self.assertTrue(left > 0.0 and self.dock.wait_for_result(rospy.Duration.from_sec(left)),
                        "no result within the sim budget")
        state, result = self.dock.get_state(), self.dock.get_result()
        report("%s result: state %d, error_code %d: %s" % (self.scenario, state,
                                                             result.error_code, result.error_msg))
        return state, result

    def assert_ended(self, state, result, codes=FAILURE_CODES):
        """Succeeded (charging on the pad), or aborted with one of ``codes``."""
        if state == GoalStatus.SUCCEEDED:
            self.assertTrue(result.success)
            self.assert_charged()
        else:
            self.assertEqual(state, GoalStatus.ABORTED, result.error_msg)
            self.assertIn(result.error_code, codes, result.error_msg)

    def assert_charged(self):
        dock = load_docks(rospy.get_param("~docks_file"))["station"]
        x, y, yaw = self.rec.pose()
        px, py = dock.pad_in_world()
        rx, ry = x + ROBOT.receiver[0] * math.cos(yaw), y + ROBOT.receiver[0] * math.sin(yaw)
        self.assertLess(math.hypot(rx - px, ry - py), PAD_TOL, "receiver off the pad")

    def assert_stopped(self, answered=True):
        """Every cmd_vel from now on zero (and some, when the pipeline still answers), the robot
        and its wheels still SETTLE later."""
        mark = self.rec.mark()
        sleep_sim(SETTLE)
        cmds = self.rec.commands_since(mark)
        if answered:
            self.assertTrue(cmds, "no cmd_vel answered the frames after the end")
        for _, c in cmds:
            self.assertEqual((c.linear.x, c.angular.z), (0.0, 0.0), "cmd_vel after the end")
        v, w = self.rec.speed()
        self.assertLess(v, STOP_SPEED, "robot still moving")
        self.assertLess(w, STOP_TURN_RATE, "robot still turning")
        with self.rec.lock:
            rim = self.rec.rim_speed()
        self.assertLess(rim, STOP_SPEED, "wheels still turning")

    def assert_alive(self, *except_nodes, respawned=()):
        """Every node but ``except_nodes`` answers; those in ``respawned`` with a new PID,
        the others with the one they had."""
        for node in NODES:
            if node in except_nodes:
                continue
            pid = node_pid(node)
            self.assertIsNotNone(pid, "%s died" % node)
            if node in respawned:
                self.assertNotEqual(pid, self.pids[node], "%s not respawned" % node)
            else:
                self.assertEqual(pid, self.pids[node], "%s restarted" % node)

    def assert_logged(self, node, *words):
        m = self.rec.warning(node, *words)
        self.assertIsNotNone(m, "no WARN from %s naming %s" % (node, words))
        report("%s logged by %s: %s" % (self.scenario, node, m.msg))

    def kill(self, node):
        """SIGKILL (no shutdown hook, no last zero); (sim time, rim speed [m/s], cmd_vel mark)
        at the kill."""
        pid = node_pid(node)
        self.assertIsNotNone(pid)
        with self.rec.lock:
            rim = self.rec.rim_speed()
        os.kill(pid, signal.SIGKILL)
        return rospy.get_time(), rim, self.rec.mark()

    # ---- scenarios ------------------------------------------------------------------------
    def scenario_detector_killed(self):
        """tag_detector killed mid-approach: the docking node commands a stop at the slot of
        the first frame the detector did not answer, or the one after it (the kill races the
        frame in flight), and the robot stops one frame later (the lockstep's latency) plus
        the wheels' ramp; roslaunch respawns the detector and the goal ends succeeded or with
        a failure code."""
        at = {}
        self.start_goal(lambda: at.update(zip(("t", "rim", "mark"), self.kill("/tag_detector"))))
        stopped = self.rec.stopped_at(at["t"])
        cmds = self.rec.commands_since(at["mark"])
        stops = [s for s, c in cmds if (c.linear.x, c.angular.z) == (0.0, 0.0)]
        self.assertTrue(stops, "no stop commanded")
        # a detector respawned at once (sim time stands while it starts) gives frames back
        # before the robot has come to rest: the docking goes on, and that is no failure to stop
        resumed = next((s for s, c in cmds if s > stops[0] and (c.linear.x, c.angular.z)
                        != (0.0, 0.0)), None)
        # the kill's time and the stop's arrival are this node's clock, which may lag the
        # bridge's by CLOCK_LAG
        command_bound = 2 * CAMERA_PERIOD + CLOCK_LAG
        stop_bound = CAMERA_PERIOD + at["rim"] / WHEEL_ACCEL + TRUTH_STEP + CLOCK_LAG
        went_on = resumed is not None and (stopped is None or resumed < stopped)
        end = resumed if went_on else stopped
        report("detector_killed: stop commanded %.3f s after the kill (bound %.3f s), %s %s s "
               "(sim) after that at %.2f m/s rim speed (bound %.3f s)"
               % (stops[0] - at["t"], command_bound, "resumed" if went_on else "stopped",
                  "never" if end is None else "%.3f" % (end - stops[0]), at["rim"], stop_bound))
        self.assertGreater(at["rim"], STOP_SPEED, "not moving at the kill")
        self.assertLessEqual(stops[0] - at["t"], command_bound + TIME_EPS, "stop commanded late")
        self.assertIsNotNone(end, "never stopped")
        # at rest, or on its way again, within the time a stop takes
        self.assertLessEqual(end - stops[0], stop_bound + TIME_EPS, "stopped late")
        self.assert_logged("/docking", "ar_pose_marker", "lost")
        state, result = self.result()
        self.assert_ended(state, result)
        self.assert_stopped()
        self.assert_alive(respawned=("/tag_detector",))

    def scenario_docking_killed(self):
        """The docking node killed mid-approach: the bridge's cmd_timeout stops the wheels
        (the last answer, to a frame in flight at the kill, may act from the next frame slot,
        one camera period after the kill)."""
        at = {}
        self.start_goal(lambda: at.update(zip(("t", "rim", "mark"), self.kill("/docking"))))
        stopped = self.rec.stopped_at(at["t"])
        self.assertIsNotNone(stopped, "never stopped")
        bound = CMD_TIMEOUT + CAMERA_PERIOD + at["rim"] / WHEEL_ACCEL + TRUTH_STEP + CLOCK_LAG
        report("docking_killed: stopped %.3f s (sim) after the kill at %.2f m/s rim speed, "
               "bound %.3f s" % (stopped - at["t"], at["rim"], bound))
        self.assertGreater(at["rim"], STOP_SPEED, "not moving at the kill")
        self.assertLessEqual(stopped - at["t"], bound, "stopped late")
        self.assert_logged("/pybullet_bridge", "cmd_timeout", "wheels stopped")
        self.assert_stopped(answered=False)
        self.assert_alive("/docking")

    def scenario_camera_stall(self):
        """No frame for STALL of sim time: the docking node commands a stop within
        FRAME_OVERDUE and two camera periods, the robot stands through the rest of the stall
        and the goal then goes on or fails with a code."""
        self.start_goal(lambda: self.camera.stall_camera(STALL))
        self.assertTrue(wait_sim(lambda: self.camera.stall is not None, EVENT_SIM), "no stall")
        start, end = self.camera.stall
        self.assert_logged("/docking", "no camera frame", "stalled")
        with self.rec.lock:
            stops = [s for s, c in self.rec.cmds
                     if s >= start and (c.linear.x, c.angular.z) == (0.0, 0.0)]
        self.assertTrue(stops, "no stop commanded in the stall")
        report("camera_stall: stall %.3f-%.3f s, stop commanded at %.3f s"
               % (start, end, stops[0]))
        self.assertLessEqual(stops[0] - start, FRAME_OVERDUE + 2 * CAMERA_PERIOD + CLOCK_LAG,
                             "stop commanded late")
        stopped = self.rec.stopped_at(start)
        self.assertIsNotNone(stopped)
        with self.rec.lock:
            rim = max(r for t, _, _, r in self.rec.truth if t <= start)
        self.assertLessEqual(stopped - start, FRAME_OVERDUE + 2 * CAMERA_PERIOD + TRUTH_STEP
                             + CLOCK_LAG + rim / WHEEL_ACCEL, "stopped late")
        state, result = self.result()
        self.assertEqual(self.rec.moving_after(stopped, end), [], "moved in the stall")
        self.assert_ended(state, result)
        self.assert_stopped()
        self.assert_alive()

    def scenario_clock_jump(self):
        """Sim time set back by JUMP mid-approach (the frames' stamps alike): the goal ends
        with failed_to_detect_dock, the robot stopped; the nodes name the jump; the action
        server is still there for the next client."""
        def inject():
            self.camera.shift(-JUMP)
            self.clock.jump(-JUMP)
        self.start_goal(inject)
        state, result = self.result()
        self.assertEqual(state, GoalStatus.ABORTED, result.error_msg)
        self.assertEqual(result.error_code, DockResult.FAILED_TO_DETECT_DOCK, result.error_msg)
        self.assertIn("time jumped back", result.error_msg)
        self.assert_logged("/docking", "sim time jumped back")
        self.assert_logged("/tag_detector", "time jumped back")
        self.assert_stopped()
        self.assert_alive()
        # the action server's status heartbeat (actionlib_status_frequency 5 Hz) goes on
        beats = []
        sub = rospy.Subscriber("dock_robot/status", GoalStatusArray,
                               lambda m: beats.append(rospy.get_time()))
        sleep_sim(SETTLE)
        sub.unregister()
        self.assertGreaterEqual(len(beats), STATUS_BEATS,
                                "dock_robot/status stopped after the jump (%d in %.1f s)"
                                % (len(beats), SETTLE))

    def scenario_bad_image(self):
        """Images of the wrong size and encoding mid-approach: named by the detector, dropped,
        and the docking goes on to charge."""
        self.start_goal(lambda: self.camera.spoil_images(BAD_FRAMES))
        self.assert_logged("/tag_detector", "%dx%d" % BAD_SIZE, "dropped")
        self.assert_logged("/tag_detector", BAD_ENCODING, "not supported")
        state, result = self.result()
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.error_msg)
        self.assertEqual(len(self.camera.spoiled), BAD_FRAMES)
        self.assert_charged()
        self.assert_stopped()
        self.assert_alive()

    def scenario_bad_camera_info(self):
        """camera_info with zeros in K mid-approach: named by the detector, ignored (the last
        good calibration kept: every frame still gives its markers), the docking charges."""
        self.start_goal(lambda: self.camera.spoil_infos(BAD_INFOS))
        self.assert_logged("/tag_detector", "camera_info", "ignored")
        state, result = self.result()
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.error_msg)
        spoiled = self.camera.spoiled_infos
        self.assertEqual(len(spoiled), BAD_INFOS)
        with self.rec.lock:
            markers = set(self.rec.markers)
        self.assertEqual([t for t in spoiled if t not in markers], [],
                         "frames of a bad camera_info without markers")
        self.assert_charged()
        self.assert_stopped()
        self.assert_alive()


def report(text):
    rospy.loginfo("test: %s", text)
    sys.stdout.write(text + "\n")


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_faults", FaultTest, sys.argv)

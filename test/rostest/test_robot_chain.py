#!/usr/bin/env python3
"""rostest: the robot chain on the simavr bench, with a real roscore and no mocks.

The firmware ELF runs unchanged on base_bench; its pty reaches the real serial bridge through a
proxy pty (autocharge.testing.chain_harness) that counts the frames passing each way and injects faults;
the .test file's launch (includes/robot_chain.launch.xml) adds the real odometry and
motor_controller with the robot's configs. The test publishes cmd_vel and judges the bench's
true wheel speeds (its STATE lines), odometry's wheel_speeds and odom, the frames the proxy saw
and the firmware's log lines on /rosout.

Bench: --supply 7.4 (two battery packs, the fix thesis 6.1 proposes: dead band 101 of 255, top
speed 16.3 rad/s) and --right-gain 0.9 (the right motor 10 % weaker: each wheel's own PI loop
must make up for it). The controller's dead-band feed-forward is 101 PWM (the launch's
deadband_pwm). cmd_vel 0.05 m/s = 1.54 rad/s per wheel, about one encoder tick per 100 ms.

Durations the firmware defines are judged on the bench's simulated clock; every wait is in host
seconds with margins for a loaded 2-core machine. The scenario (``~scenario``) picks one class:
tracking, controller_dies, link_faults (one .test file each).
"""
import math
import os
import random
import shutil
import signal
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3, Vector3Stamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log

from autocharge.robot_model import package_robot

from autocharge.testing import chain_harness as harness
from nodes import node_pid

BENCH_OPTIONS = ["--supply", "7.4", "--right-gain", "0.9"]
STEP_SPEED = 0.05         # [m/s] cmd_vel step; reachable: 1.54 of 16.3 rad/s at 7.4 V
SETTLE = 1.5              # [s] sim: settling time allowed after a step
WINDOW = 2.0              # [s] sim: judged window after SETTLE
SPEED_REL_TOL = 0.10      # [-] mean true wheel speed over WINDOW vs the target
ODOM_SPEED_REL_TOL = 0.15  # [-] mean of wheel_speeds over WINDOW vs the target: the window's
                           # ends cut up to a tick each, 2 ticks / 2 s = 10 % of the target
RIPPLE_REL_TOL = 0.6      # [-] every STATE sample after SETTLE: the PI's limit cycle on
                          # one-tick measurements swings the wheel by about +-35 %
TRAVEL_TOL_TICKS = 3      # [ticks] odom's travel over WINDOW vs the bench's edges (0.1 s
                          # alignment of the two clocks = 1.5 ticks at 1.54 rad/s)
STOP_CMD_LIMIT = 0.35     # [s] sim: cmd_vel 0 -> PWM 0 at the motors (10 Hz control + link)
STILL = 0.02              # [rad/s] a wheel at rest
STOP_LIMIT = 0.6          # [s] sim: controller killed -> motors stopped
CMD_TIMEOUT = 0.5         # [s] the firmware's CMD_TIMEOUT_MS
CMD_TIMEOUT_TOL = 0.08    # [s] its measurement: log frame at 57600 baud, bridge, clock mapping
STATE_PERIOD = harness.STATE_PERIOD  # [s] sim
OUTAGE = 1.0              # [s] host: the pty stays closed at least this long
IN_FLIGHT = 0.05          # [s] sim: a motor_pwm already on its way at the kill
DELIVERY = 0.3            # [s] host: a message already on its way when the pty closed
RECOVERY_LIMIT = 3.0      # [s] host: pty back -> wheel_encoder on ROS (reconnect_interval 1 s)
DRIVE_RECOVERY_LIMIT = 4.0  # [s] host: pty back -> the motors follow cmd_vel again
GARBAGE_BYTES = 512       # [bytes] one burst of random bytes
GARBAGE_SEED = 3          # the burst's content is the same on every run
GARBAGE_RECOVERY_LIMIT = 1.0  # [s] host: burst -> next wheel_encoder (a fake header in the
                              # garbage may hold frames back for frame_timeout, 0.5 s)
REVERSE_LIMIT = 1.5       # [s] sim: a new cmd_vel after the burst -> the wheels turn back
MAX_TICKS = 10            # [ticks] per 0.1 s at 0.05 m/s: about 1 (2.5 with ripple)
WAIT = 20.0               # [s] host: longest wait for the chain to come up


def mean(values):
    values = list(values)
    return sum(values) / len(values)


class ChainTest(unittest.TestCase):
    """Bench, proxy and bridge for one scenario; cmd_vel at 10 Hz from ``drive()``."""

    @classmethod
    def setUpClass(cls):
        cls.radius = package_robot().wheel_radius  # [m] the URDF's, as the nodes read it
        cls.m_per_tick = 2 * math.pi * cls.radius / rospy.get_param(
            "/odometry/ticks_per_revolution")  # [m] of wheel travel per encoder tick
        cls.tmp = tempfile.mkdtemp(prefix="robot_chain_")
        cls.addClassCleanup(shutil.rmtree, cls.tmp, True)
        cls.bench = harness.Bench(BENCH_OPTIONS)
        cls.addClassCleanup(cls.bench.stop)
        cls.proxy = harness.PtyProxy(cls.bench.pty, os.path.join(cls.tmp, "ttyBASE"))
        cls.addClassCleanup(cls.proxy.close)
        cls.encoder, cls.speeds, cls.odom = harness.Recorder(), harness.Recorder(), \
            harness.Recorder()
        cls.rosout, cls.diag = harness.Recorder(), harness.Recorder()
        rospy.Subscriber("wheel_encoder", Vector3, cls.encoder.put)
        rospy.Subscriber("wheel_speeds", Vector3Stamped, cls.speeds.put)
        rospy.Subscriber("odom", Odometry, cls.odom.put)
        rospy.Subscriber("/rosout", Log, cls.rosout.put)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.diag.put)
        cls.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        cls.cmd_lock = threading.Lock()
        cls.cmd = 0.0  # [m/s]
        cls.cmd_timer = rospy.Timer(rospy.Duration(0.1), lambda event: cls._publish_cmd())
        cls.addClassCleanup(cls._shutdown_cmd)
        cls.bridge = harness.start_bridge(cls.proxy.link_path, connect_delay=0.0)
        cls.addClassCleanup(harness.stop_process, cls.bridge)
        # up: odometry turns the firmware's ticks into speeds, the controller's PWM reaches it
        if not cls.speeds.wait(timeout=WAIT):
            raise AssertionError("no wheel_speeds: bridge or odometry not up")
        deadline = time.monotonic() + WAIT
        while "motor_pwm" not in cls.proxy.topic_ids() or \
                not cls.proxy.to_device.count(cls.proxy.topic_ids()["motor_pwm"]):
            if time.monotonic() > deadline:
                raise AssertionError("no motor_pwm frame reached the firmware")
            time.sleep(0.05)
        cls.pwm_id = cls.proxy.topic_ids()["motor_pwm"]

    @classmethod
    def _publish_cmd(cls):
        with cls.cmd_lock:
            msg = Twist()
            msg.linear.x = cls.cmd
            cls.cmd_pub.publish(msg)

    @classmethod
    def _shutdown_cmd(cls):
        cls.cmd_timer.shutdown()
        with cls.cmd_lock:
            cls.cmd = 0.0
        cls._publish_cmd()

    def drive(self, v):
        """Command v [m/s] from now on; returns the simulated time [s] of the step."""
        with self.cmd_lock:
            type(self).cmd = v  # the class's: the timer publishes it
        self._publish_cmd()
        return self.bench.sim_time()

    def wait_sim(self, t):
        """Wait until the bench's clock reaches t [s] (sim)."""
        ahead = max(0.0, t - self.bench.sim_time())
        self.assertTrue(self.bench.wait_sim(t, 3 * ahead + 5.0),
                        "the bench did not reach t=%.1f s" % t)

    def in_sim_window(self, recorder, t0, t1):
        """Messages of ``recorder`` whose arrival maps to sim time t0..t1 [s]."""
        return [m for t, m in recorder.since(0.0) if t0 <= self.bench.sim_time(t) <= t1]

    def odom_x_at(self, t):
        """odom's x [m] of the last message arriving before sim time t [s]."""
        before = [m for h, m in self.odom.since(0.0) if self.bench.sim_time(h) <= t]
        self.assertTrue(before, "no odom before t=%.1f s" % t)
        return before[-1].pose.pose.position.x

    def check_tracking(self, t_step, v):
        """After a step to v [m/s] at sim time t_step [s]: the wheels' true speed, odometry's
        wheel_speeds and odom's travel over [t_step + SETTLE, + WINDOW]."""
        target = v / self.radius  # [rad/s] both wheels
        t0, t1 = t_step + SETTLE, t_step + SETTLE + WINDOW
        self.wait_sim(t1 + STATE_PERIOD)
        states = self.bench.states_between(t0, t1)
        self.assertGreaterEqual(len(states), round(WINDOW / STATE_PERIOD) - 1)
        for wheel in ("l", "r"):
            w = [s["w_" + wheel] for s in states]
            rospy.loginfo("step %+.2f m/s: true w_%s mean %.3f rad/s (target %.3f), %.3f..%.3f",
                          v, wheel, mean(w), target, min(w), max(w))
            self.assertAlmostEqual(mean(w), target, delta=SPEED_REL_TOL * abs(target),
                                   msg="true w_%s" % wheel)
            for s in states:
                self.assertEqual(s["dir_" + wheel], 1 if v > 0 else -1, s)
                self.assertAlmostEqual(s["w_" + wheel], target,
                                       delta=RIPPLE_REL_TOL * abs(target), msg=str(s))
        measured = self.in_sim_window(self.speeds, t0, t1)
        self.assertGreaterEqual(len(measured), round(WINDOW / STATE_PERIOD) - 2)
        for axis in ("x", "y"):
            m = mean(getattr(msg.vector, axis) for msg in measured)
            rospy.loginfo("step %+.2f m/s: wheel_speeds.%s mean %.3f rad/s", v, axis, m)
            self.assertAlmostEqual(m, target, delta=ODOM_SPEED_REL_TOL * abs(target),
                                   msg="wheel_speeds.%s" % axis)
        # odom's travel counts the firmware's ticks: it matches the bench's encoder edges
        # (unsigned) and the commanded distance
        dx = self.odom_x_at(t1) - self.odom_x_at(t0)
        edges = mean(states[-1]["edges_" + k] - states[0]["edges_" + k] for k in ("l", "r"))
        travel = (1 if v > 0 else -1) * edges * self.m_per_tick
        rospy.loginfo("step %+.2f m/s: odom dx %.4f m, bench edges %.4f m", v, dx, travel)
        self.assertAlmostEqual(dx, travel, delta=TRAVEL_TOL_TICKS * self.m_per_tick)
        self.assertAlmostEqual(dx, v * (states[-1]["t"] - states[0]["t"]),
                               delta=SPEED_REL_TOL * abs(v) * WINDOW + TRAVEL_TOL_TICKS
                               * self.m_per_tick)

    def wait_state(self, pred, t_from, limit):
        """First STATE at sim time >= t_from with pred(state) true, within ``limit`` [s] sim."""
        self.wait_sim(t_from + limit + STATE_PERIOD)
        for s in self.bench.states_between(t_from, t_from + limit + STATE_PERIOD):
            if pred(s):
                return s
        return None


def driving(s):
    return s["duty_l"] > 0 and s["duty_r"] > 0


def stopped(s):
    return s["duty_l"] == 0 and s["duty_r"] == 0


class TrackingTest(ChainTest):
    def test_1_step_is_tracked(self):
        self.check_tracking(self.drive(STEP_SPEED), STEP_SPEED)

    def test_2_reversal(self):
        self.check_tracking(self.drive(-STEP_SPEED), -STEP_SPEED)

    def test_3_zero_command_stops(self):
        t = self.drive(0.0)
        s = self.wait_state(stopped, t, STOP_CMD_LIMIT)
        self.assertIsNotNone(s, "PWM not 0 within %.2f s of cmd_vel 0" % STOP_CMD_LIMIT)
        self.wait_sim(t + 1.0)
        self.assertLess(abs(self.bench.state()["w_l"]), STILL)
        self.assertLess(abs(self.bench.state()["w_r"]), STILL)


class ControllerDiesTest(ChainTest):
    def test_motors_stop_when_the_controller_dies(self):
        t = self.drive(STEP_SPEED)
        self.wait_sim(t + SETTLE)
        self.assertTrue(driving(self.bench.state()), self.bench.state())
        pid = node_pid("/motor_controller")
        self.assertIsNotNone(pid, "motor_controller does not answer")
        os.kill(pid, signal.SIGKILL)  # no shutdown hook, no zero
        t_kill = time.monotonic()
        s_kill = self.bench.sim_time(t_kill)
        log = self.rosout.wait(lambda m: "no motor_pwm for 500 ms" in m.msg, t_kill, WAIT)
        self.assertIsNotNone(log, "the firmware never logged its command timeout")
        s_log = self.bench.sim_time(log[0])
        s_last = self.bench.sim_time(max(self.proxy.to_device.times(self.pwm_id)))
        sys.stdout.write("CONTROLLER_DIES stop after kill %.3f s, after last motor_pwm %.3f s"
                         " (sim)\n" % (s_log - s_kill, s_log - s_last))
        self.assertLessEqual(s_last, s_kill + IN_FLIGHT, "motor_pwm after the kill")
        self.assertLess(s_log - s_kill, STOP_LIMIT)
        self.assertAlmostEqual(s_log - s_last, CMD_TIMEOUT, delta=CMD_TIMEOUT_TOL)
        # the bench's own view: PWM 0 from then on, wheels at rest
        s = self.wait_state(stopped, s_kill, STOP_LIMIT)
        self.assertIsNotNone(s, "PWM not 0 within %.2f s of the kill" % STOP_LIMIT)
        self.wait_sim(s_kill + 1.5)
        after = self.bench.states_between(s["t"])
        self.assertTrue(all(stopped(x) for x in after))
        self.assertLess(abs(after[-1]["w_l"]), STILL)
        self.assertLess(abs(after[-1]["w_r"]), STILL)


class LinkFaultsTest(ChainTest):
    def setUp(self):
        t = self.drive(STEP_SPEED)
        self.wait_sim(t + SETTLE)
        self.assertTrue(driving(self.bench.state()), self.bench.state())

    def garbage(self):
        rng = random.Random(GARBAGE_SEED)
        return bytes(rng.randrange(256) for _ in range(GARBAGE_BYTES))

    def test_1_pty_closed_and_reopened(self):
        t_unplug = self.proxy.unplug()
        # without commands the firmware stops the motors (its 0.5 s timeout) ...
        s = self.wait_state(stopped, self.bench.sim_time(t_unplug), STOP_LIMIT)
        self.assertIsNotNone(s, "the motors kept running on a closed link")
        time.sleep(max(0.0, t_unplug + OUTAGE - time.monotonic()))
        t_plug = self.proxy.plug()
        got = self.encoder.wait(since=t_plug, timeout=WAIT)
        self.assertIsNotNone(got, "no wheel_encoder after the pty came back")
        self.assertEqual(self.encoder.since(t_unplug + DELIVERY, t_plug), [],
                         "wheel_encoder while the pty was closed")
        # ... and they follow cmd_vel again once it is back
        s_plug = self.bench.sim_time(t_plug)
        s = self.wait_state(driving, s_plug, DRIVE_RECOVERY_LIMIT)
        self.assertIsNotNone(s, "the motors did not drive again after the pty came back")
        sys.stdout.write("RECOVERY pty reopened: wheel_encoder after %.3f s, driving after "
                         "%.3f s\n" % (got[0] - t_plug, s["t"] - s_plug))
        self.assertLess(got[0] - t_plug, RECOVERY_LIMIT)

    def test_2_garbage_towards_the_bridge(self):
        diag = self.diag.wait(since=time.monotonic(), timeout=WAIT)
        before = self._diag_value(diag[1], "garbage bytes")
        enc_id = self.proxy.topic_ids()["wheel_encoder"]
        t_inj = time.monotonic()
        self.proxy.inject(to_host=self.garbage())
        # the first frame behind the garbage in the bridge's byte stream, then its message
        deadline = time.monotonic() + WAIT
        while not self.proxy.to_host.times(enc_id, t_inj):
            self.assertLess(time.monotonic(), deadline, "the firmware stopped publishing")
            time.sleep(0.01)
        t_frame = self.proxy.to_host.times(enc_id, t_inj)[0]
        got = self.encoder.wait(since=t_frame, timeout=WAIT)
        self.assertIsNotNone(got, "no wheel_encoder after the garbage")
        sys.stdout.write("RECOVERY garbage to the bridge: wheel_encoder after %.3f s\n"
                         % (got[0] - t_inj))
        self.assertLess(got[0] - t_inj, GARBAGE_RECOVERY_LIMIT)
        counted = self.diag.wait(lambda a: self._diag_value(a, "garbage bytes") > before,
                                 t_inj, WAIT)
        self.assertIsNotNone(counted, "the bridge's diagnostics never counted the garbage")
        # and what follows is the firmware's data again: whole, forward tick counts
        # (from DELIVERY on: a corrupted frame that passed the 8-bit checksum is not one)
        later = [m for _, m in self.encoder.since(got[0] + DELIVERY, got[0] + DELIVERY + 1.0)]
        self.assertGreaterEqual(len(later), 5)
        for m in later:
            for ticks in (m.x, m.y):
                self.assertTrue(ticks == int(ticks) and 0 <= ticks <= MAX_TICKS, later)

    def test_3_garbage_towards_the_firmware(self):
        self.proxy.inject(to_device=self.garbage())
        # commands after the burst are still taken: the wheels follow a reversal
        t = self.drive(-STEP_SPEED)
        s = self.wait_state(lambda x: x["w_l"] < 0 and x["w_r"] < 0, t, REVERSE_LIMIT)
        self.assertIsNotNone(s, "the firmware took no command after the garbage")
        sys.stdout.write("RECOVERY garbage to the firmware: wheels reversed %.3f s after the "
                         "new command\n" % (s["t"] - t))
        self.assertEqual(self.proxy.lost_to_device, 0, "the burst did not reach the firmware")

    @staticmethod
    def _diag_value(array, key):
        for status in array.status:
            if status.name.endswith("rosserial link"):
                for kv in status.values:
                    if kv.key == key:
                        return int(kv.value)
        return -1


SCENARIOS = {"tracking": TrackingTest, "controller_dies": ControllerDiesTest,
             "link_faults": LinkFaultsTest}

if __name__ == "__main__":
    rospy.init_node("test_robot_chain")
    scenario = rospy.get_param("~scenario")
    rostest.rosrun("autocharge", "robot_chain_" + scenario, SCENARIOS[scenario], sys.argv)

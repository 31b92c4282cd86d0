#!/usr/bin/env python3
"""rostest: the real teleop_keyboard node typed at through a pseudo-terminal; cmd_vel checked.

The node's private parameters come from config/teleop.yaml (loaded by teleop.test); each test
overrides the ones it exercises before it starts the node.
"""
import os
import pty
import select
import signal
import subprocess
import sys
import termios
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from geometry_msgs.msg import Twist

SPEED_TOL = 1e-6      # [m/s] / [rad/s]: float64 on the wire, products of decimal factors
START_TIMEOUT = 30.0  # [s] node start-up (python + rospy on a busy 2-core machine)
MSG_TIMEOUT = 5.0     # [s] a key to its cmd_vel
EXIT_TIMEOUT = 10.0   # [s] CTRL-C / SIGINT to process exit
NODE = "/teleop_keyboard"
ZERO = (0.0, 0.0, 0.0, 0.0)


def wait_for(predicate, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


class TeleopProcess:
    """teleop_keyboard started on a fresh pty; keys are written to the pty's master side."""

    def __init__(self, stdin_tty=True, **params):
        for name, value in params.items():
            rospy.set_param(NODE + "/" + name, value)
        self.master, self.slave = pty.openpty()
        self.tty_before = termios.tcgetattr(self.slave)
        script = os.path.join(rospkg.RosPack().get_path("autocharge"), "scripts",
                              "teleop_keyboard")
        stdin = self.slave if stdin_tty else subprocess.DEVNULL
        self.proc = subprocess.Popen([sys.executable, script, "__name:=teleop_keyboard"],
                                     stdin=stdin, stdout=self.slave, stderr=self.slave)
        self.output = b""
        self._run = True
        self._reader = threading.Thread(target=self._drain, daemon=True)
        self._reader.start()

    def _drain(self):
        # Keep the pty from filling up, and keep what the node showed for the checks.
        while self._run:
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if ready:
                try:
                    self.output += os.read(self.master, 4096)
                except OSError:
                    return

    def type(self, key):
        os.write(self.master, key.encode("latin-1"))

    def close(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(EXIT_TIMEOUT)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._run = False
        self._reader.join()
        os.close(self.master)
        os.close(self.slave)


class TestTeleop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_teleop")
        cls.lock = threading.Lock()
        cls.received = []  # (monotonic time [s], (vx, vy, vz, wz))
        cls.sub = rospy.Subscriber("cmd_vel", Twist, cls.on_cmd, queue_size=100)

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.received.append((time.monotonic(),
                                 (msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.z)))

    def count(self):
        with self.lock:
            return len(self.received)

    def last(self):
        with self.lock:
            return self.received[-1][1]

    def assert_cmd(self, got, expected):
        for g, e in zip(got, expected):
            self.assertAlmostEqual(g, e, delta=SPEED_TOL, msg="%s != %s" % (got, expected))

    def start(self, **params):
        node = TeleopProcess(**params)
        self.addCleanup(node.close)
        self.assertTrue(wait_for(lambda: b"currently:" in node.output, START_TIMEOUT),
                        "no help screen: %r" % node.output[-500:])
        self.assertTrue(wait_for(lambda: self.sub.get_num_connections() > 0, START_TIMEOUT),
                        "cmd_vel never connected: %r" % node.output[-800:])
        # The publisher side may add the connection a moment after the subscriber sees it:
        # press the stop key until its zero Twist arrives, then every key counts.
        end = time.monotonic() + START_TIMEOUT
        n = self.count()
        while self.count() == n and time.monotonic() < end:
            node.type("k")
            wait_for(lambda: self.count() > n, 0.2)
        self.assertGreater(self.count(), n, "no cmd_vel for the stop key")
        time.sleep(0.3)  # a second "k" may still be on its way
        return node

    def press(self, node, key, expected, repeating=False):
        """Type ``key``; the first cmd_vel after it must be ``expected`` (with a repeat timer
        running, an old command may still come first: then the first one that matches)."""
        t_key = time.monotonic()
        node.type(key)

        def after():
            with self.lock:
                return [c for t, c in self.received if t > t_key]

        def seen():
            cmds = after()
            return bool(cmds) and (any(self.close(c, expected) for c in cmds) if repeating
                                   else True)

        self.assertTrue(wait_for(seen, MSG_TIMEOUT), "no cmd_vel %s for %r" % (expected, key))
        cmds = after()
        self.assert_cmd(next(c for c in cmds if self.close(c, expected)) if repeating
                        else cmds[0], expected)

    @staticmethod
    def close(got, expected):
        return all(abs(g - e) <= SPEED_TOL for g, e in zip(got, expected))

    def assert_exits_cleanly(self, node, code):
        self.assertTrue(wait_for(lambda: node.proc.poll() is not None, EXIT_TIMEOUT))
        self.assertEqual(node.proc.returncode, code, node.output[-500:])
        self.assertEqual(termios.tcgetattr(node.slave), node.tty_before, "terminal not restored")

    def test_keys_to_cmd_vel_then_ctrl_c(self):
        # speed 0.2 m/s and turn 0.7 rad/s come from config/teleop.yaml
        node = self.start(key_timeout=0.0, repeat_rate=0.0, max_speed=0.0, holonomic=False)
        self.assertIn(b"u    i    o", node.output)
        self.press(node, "i", (0.2, 0.0, 0.0, 0.0))
        self.press(node, "q", (0.22, 0.0, 0.0, 0.0))   # +10 %, still forward
        self.press(node, "l", (0.0, 0.0, 0.0, -0.77))
        self.press(node, "J", ZERO)                    # strafe only: nothing for diff-drive
        self.press(node, "u", (0.22, 0.0, 0.0, 0.77))
        self.press(node, "k", ZERO)
        self.press(node, ".", (-0.22, 0.0, 0.0, 0.77))
        n = self.count()
        time.sleep(1.0)
        self.assertEqual(self.count(), n, "published without a key at repeat_rate 0")
        self.press(node, "\x03", ZERO)
        self.assert_exits_cleanly(node, 0)

    def test_repeat_rate_key_timeout_limit_and_sigint(self):
        rate, timeout = 10.0, 1.0  # [Hz], [s]
        node = self.start(key_timeout=timeout, repeat_rate=rate, max_speed=0.21)
        self.press(node, "i", (0.2, 0.0, 0.0, 0.0), repeating=True)
        t_key = time.monotonic()  # before the last key: the node reads it later
        self.press(node, "q", (0.21, 0.0, 0.0, 0.0), repeating=True)  # clamped to max_speed
        self.assertTrue(wait_for(lambda: self.last() == ZERO, timeout + MSG_TIMEOUT))
        with self.lock:
            moving = [t for t, c in self.received if t > t_key and c != ZERO]
            t_stop = min(t for t, c in self.received if t > t_key and c == ZERO)
        self.assertTrue(all(t < t_stop for t in moving), "moved again after the timeout")
        # stopped one key_timeout after the last key (+ the node's 0.1 s key poll + slack)
        self.assertGreater(t_stop - t_key, timeout)
        self.assertLess(t_stop - t_key, timeout + 0.6)
        # repeated meanwhile at about repeat_rate (timer jitter on a loaded machine)
        self.assertGreaterEqual(len(moving), int(0.5 * rate * timeout))
        self.assertLessEqual(len(moving), int(1.5 * rate * timeout) + 1)
        self.press(node, "j", (0.0, 0.0, 0.0, 0.77), repeating=True)  # turn 0.7 * 1.1
        node.proc.send_signal(signal.SIGINT)           # as roslaunch stops a node
        self.assert_exits_cleanly(node, 0)
        self.assertTrue(wait_for(lambda: self.last() == ZERO, MSG_TIMEOUT))

    def test_hangup_stops_the_robot(self):
        node = self.start(key_timeout=0.0, repeat_rate=0.0, max_speed=0.0)
        self.press(node, "i", (0.2, 0.0, 0.0, 0.0))
        node.proc.send_signal(signal.SIGHUP)           # the terminal window was closed
        self.assert_exits_cleanly(node, 0)
        self.assertTrue(wait_for(lambda: self.last() == ZERO, MSG_TIMEOUT))

    def test_refuses_to_run_without_a_terminal(self):
        node = TeleopProcess(stdin_tty=False, key_timeout=0.0, repeat_rate=0.0)
        self.addCleanup(node.close)
        self.assertTrue(wait_for(lambda: node.proc.poll() is not None, START_TIMEOUT))
        self.assertEqual(node.proc.returncode, 1)
        self.assertIn(b"not a terminal", node.output)


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_teleop", TestTeleop)

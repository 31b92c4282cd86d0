"""teleop_keyboard node: keys from the terminal -> ``cmd_vel`` (thesis 4.3, figure 4.15).

The key logic is autocharge.base.teleop.KeyTeleop; this class owns the terminal and the publisher.
The terminal is put in raw mode (no echo, no line buffering, CTRL-C arrives as a key; output
processing kept so the help and the log stay readable) and restored on every exit. A zero
Twist is published on every exit path.
"""
import os
import select
import signal
import sys
import termios
import threading
import time

import rospy
from geometry_msgs.msg import Twist

from autocharge.ros import params
from autocharge.base.teleop import NO_KEY, SPEED_BINDINGS, KeyTeleop, TeleopConfig, help_text
from autocharge.ros.publishers import Publisher

POLL_PERIOD = 0.1  # [s] longest wait for a key: how soon shutdown and key_timeout are seen
FLUSH_TIME = 0.2   # [s] wait after the last zero Twist so it leaves the publisher queue


def set_raw(fd):
    """Raw keyboard input on terminal ``fd``: one key per read, no echo, no signals."""
    mode = termios.tcgetattr(fd)
    mode[3] &= ~(termios.ICANON | termios.ECHO | termios.ISIG | termios.IEXTEN)  # lflag
    mode[6][termios.VMIN] = 1
    mode[6][termios.VTIME] = 0
    termios.tcsetattr(fd, termios.TCSANOW, mode)


def read_key(fd, timeout):
    """One key from ``fd`` within ``timeout`` [s]: a 1-character string, NO_KEY, or None at
    end of input (the terminal was closed)."""
    ready, _, _ = select.select([fd], [], [], timeout)
    if not ready:
        return NO_KEY
    try:
        data = os.read(fd, 1)
    except OSError:  # EIO: the terminal went away
        return None
    # latin-1 maps every byte to one character; non-ASCII bytes fall under "anything else".
    return data.decode("latin-1") if data else None


class TeleopNode:
    def __init__(self):
        self.cfg = params.load(TeleopConfig)
        self.teleop = KeyTeleop(self.cfg)
        self.pub = Publisher("cmd_vel", Twist, queue_size=1)
        self._lock = threading.RLock()  # shared with the repeat thread; re-entrant for the
        # SIGINT handler, which runs stop() in the main thread, maybe inside _publish
        self._twist = Twist()
        self._sent = (0.0, 0.0, 0.0, 0.0)  # last command published, (vx, vy, vz, wz)
        self._done = threading.Event()
        rospy.on_shutdown(self.stop)
        if self.cfg.repeat_rate > 0:
            # Wall-clock thread, not rospy.Timer: keys are human time, and a paused or absent
            # /clock (use_sim_time) must not stop the repeats.
            threading.Thread(target=self._repeat, daemon=True).start()

    def run(self):
        """Read keys until CTRL-C or shutdown; returns the process exit code."""
        fd = sys.stdin.fileno()
        if not os.isatty(fd):
            rospy.logfatal("teleop_keyboard: stdin is not a terminal; run it with rosrun, or in "
                           "a launch file with launch-prefix=\"xterm -e\"")
            self.stop()
            return 1
        saved = termios.tcgetattr(fd)
        # A closed terminal window must stop the robot too (SIGHUP would kill us silently).
        signal.signal(signal.SIGHUP, lambda *_: rospy.signal_shutdown("terminal hung up"))
        code = 0
        rospy.loginfo("teleop_keyboard: reading keys, publishing %s",
                      rospy.resolve_name("cmd_vel"))
        try:
            set_raw(fd)
            self._show(help_text(self.cfg) + self.teleop.status())
            while not rospy.is_shutdown():
                key = read_key(fd, POLL_PERIOD)
                if key is None:
                    rospy.logerr("teleop_keyboard: terminal closed, stopping")
                    code = 1
                    break
                cmd = self.teleop.update(key, time.monotonic())
                if key in SPEED_BINDINGS:
                    self._show(self.teleop.status())
                # Publish on every key (as teleop_twist_keyboard does) and when the timeout
                # stopped the robot; nothing while idle.
                if key != NO_KEY or cmd != self._sent:
                    self._publish(cmd)
                if self.teleop.quit:
                    rospy.loginfo("teleop_keyboard: CTRL-C, stopped")
                    break
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)
            self.stop()
        if not rospy.is_shutdown():
            time.sleep(FLUSH_TIME)
        return code

    def _show(self, text):
        # The help screen and the speed line are the user interface, not log output.
        sys.stdout.write(text + "\n")
        sys.stdout.flush()

    def _publish(self, cmd):
        twist = Twist()
        twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.z = cmd
        with self._lock:
            self._twist = twist
            self._sent = cmd
            self.pub.publish(twist)
        rospy.logdebug("teleop_keyboard: v (%.3f, %.3f, %.3f) m/s, w %.3f rad/s" % cmd)

    def _repeat(self):
        period = 1.0 / self.cfg.repeat_rate  # [s]
        while not self._done.wait(period) and not rospy.is_shutdown():
            with self._lock:
                self.pub.publish(self._twist)

    def stop(self):
        """Safe state: zero velocity (every exit path, and rospy.on_shutdown)."""
        self._done.set()
        with self._lock:
            self._twist = Twist()
            self._sent = (0.0, 0.0, 0.0, 0.0)
            try:
                self.pub.publish(self._twist)
            except rospy.ROSException as e:  # publisher already closed at the very end
                rospy.logdebug("teleop_keyboard: zero Twist not sent: %s", e)

"""ROS node around autocharge.base.wheel_control: cmd_vel + wheel_speeds -> motor_pwm.

Subscribes ``cmd_vel`` (geometry_msgs/Twist: linear.x [m/s], angular.z [rad/s]) and
``wheel_speeds`` (geometry_msgs/Vector3Stamped: x left, y right measured wheel speed [rad/s],
from the odometry node). Publishes ``motor_pwm`` (geometry_msgs/Vector3: x left, y right PWM
in -max_pwm..max_pwm, whole numbers, sign = direction; z 0) every control step, zero while
stopped: no cmd_vel for cmd_timeout, no or stale wheel_speeds, bad input, and at shutdown.
"""
import dataclasses
import threading
import time

import rospy
from geometry_msgs.msg import Twist, Vector3, Vector3Stamped

from autocharge import geometry
from autocharge.config import check
from autocharge.base.wheel_control import WheelSpeedConfig, WheelSpeedController
from autocharge.ros import params
from autocharge.ros.publishers import Publisher


@dataclasses.dataclass
class MotorControllerNodeConfig(WheelSpeedConfig):
    cmd_timeout: float = 0.5    # [s] stop when the last cmd_vel is older
    speed_timeout: float = 0.5  # [s] stop when the last wheel_speeds is older
    rate: float = 10.0          # [Hz] control rate; 0 = one step per wheel_speeds message

    def __post_init__(self):
        WheelSpeedConfig.__post_init__(self)
        self.cmd_timeout = check("cmd_timeout", self.cmd_timeout, 0.0, 60.0, low_open=True)
        self.speed_timeout = check("speed_timeout", self.speed_timeout, 0.0, 60.0,
                                   low_open=True)
        self.rate = check("rate", self.rate, 0.0, 1000.0)


class MotorControllerNode:
    def __init__(self):
        self.config = params.load(MotorControllerNodeConfig,
                                  defaults=params.wheel_defaults(params.robot_model()))
        self.controller = WheelSpeedController(self.config)
        self.lock = threading.Lock()
        self.cmd = None         # (v [m/s], w [rad/s]) of the last cmd_vel
        self.cmd_time = None    # [s] its arrival time
        self.speeds = None      # (left, right) [rad/s] of the last wheel_speeds
        self.speeds_time = None  # [s] its arrival time
        self.last_step = None   # [s] time of the previous PI step (None while stopped)
        self.stop_reason = "starting"
        self.closed = False     # set at shutdown: no step may publish after the final zero
        self.pub = Publisher("motor_pwm", Vector3, queue_size=1)
        self.cmd_sub = rospy.Subscriber("cmd_vel", Twist, self.on_cmd, queue_size=1)
        self.speed_sub = rospy.Subscriber("wheel_speeds", Vector3Stamped, self.on_speeds,
                                          queue_size=1)
        # With rate 0 the steps follow wheel_speeds; the timer then only stops the motors
        # when wheel_speeds stop coming.
        period = 1.0 / self.config.rate if self.config.rate > 0 else self.config.speed_timeout / 2
        self.timer = rospy.Timer(rospy.Duration(period), self.on_timer)
        rospy.on_shutdown(self.shutdown)
        rospy.loginfo("motor_controller: PI kp=%g PWM/(rad/s) ki=%g PWM/rad, %s",
                      self.config.kp, self.config.ki,
                      "%g Hz" % self.config.rate if self.config.rate > 0
                      else "one step per wheel_speeds message")

    def on_cmd(self, msg):
        now = rospy.Time.now().to_sec()
        with self.lock:
            if geometry.all_finite(msg.linear.x, msg.angular.z):
                self.cmd, self.cmd_time = (msg.linear.x, msg.angular.z), now
                return
            self.cmd = None  # stop at once rather than keep driving on the previous command
        rospy.logwarn_throttle(5.0, "motor_controller: cmd_vel not finite (%r, %r): stopping"
                               % (msg.linear.x, msg.angular.z))

    def on_speeds(self, msg):
        now = rospy.Time.now().to_sec()
        with self.lock:
            if geometry.all_finite(msg.vector.x, msg.vector.y):
                self.speeds, self.speeds_time = (msg.vector.x, msg.vector.y), now
            else:
                self.speeds = None
        if not geometry.all_finite(msg.vector.x, msg.vector.y):
            rospy.logwarn_throttle(5.0, "motor_controller: wheel_speeds not finite (%r, %r): "
                                   "stopping" % (msg.vector.x, msg.vector.y))
        if self.config.rate == 0:
            self.step(now)

    def on_timer(self, event):
        now = rospy.Time.now().to_sec()
        if self.config.rate > 0 or self._speeds_stale(now):
            self.step(now)

    def _speeds_stale(self, now):
        return self.speeds is None or now - self.speeds_time > self.config.speed_timeout

    def step(self, now):
        """One control step at time ``now`` [s]: publishes the PWM."""
        with self.lock:
            if self.closed:
                return
            left, right = self._compute(now)
            self.pub.publish(Vector3(float(round(left)), float(round(right)), 0.0))

    def _compute(self, now):
        c = self.config
        if self.cmd is None or now - self.cmd_time > c.cmd_timeout:
            return self._stop("no cmd_vel for %.2f s" % c.cmd_timeout, warn=False)
        if self.cmd == (0.0, 0.0):
            return self._stop("zero cmd_vel", warn=False)
        if self._speeds_stale(now):
            return self._stop("wheel_speeds missing or older than %.2f s" % c.speed_timeout,
                              warn=True)
        dt = 0.0 if self.last_step is None else now - self.last_step
        if not 0.0 <= dt <= c.speed_timeout:
            dt = 0.0  # a stalled timer or a clock jump: no integration over it
        try:
            pwm = self.controller.update(self.cmd[0], self.cmd[1], self.speeds[0],
                                         self.speeds[1], dt)
        except ValueError as e:
            return self._stop("bad input: %s" % e, warn=True)
        self.last_step = now
        if self.stop_reason is not None:
            rospy.loginfo("motor_controller: following cmd_vel (was stopped: %s)"
                          % self.stop_reason)
            self.stop_reason = None
        # Thesis figure 6.2's log lines: desired and measured speeds, motor input.
        rospy.logdebug("des: left [%.3f] right [%.3f] rad/s, odom: left [%.3f] right [%.3f] "
                       "rad/s, INPUT: left [%.0f] right [%.0f] PWM",
                       self.controller.target_left, self.controller.target_right,
                       self.speeds[0], self.speeds[1], pwm[0], pwm[1])
        return pwm

    def _stop(self, reason, warn):
        if warn:
            rospy.logwarn_throttle(5.0, "motor_controller: stopped: %s" % reason)
        if self.stop_reason != reason:
            if not warn:
                rospy.loginfo("motor_controller: stopped: %s" % reason)
            self.stop_reason = reason
        self.last_step = None
        return self.controller.stop()

    def shutdown(self):
        """rospy.on_shutdown hook: runs before rospy closes its topics, so the zero goes out."""
        self.timer.shutdown()
        with self.lock:
            self.closed = True
            self.controller.stop()
            self.pub.publish(Vector3(0.0, 0.0, 0.0))
        time.sleep(0.1)  # let the publisher's queue thread send it before the process ends
        rospy.loginfo("motor_controller: shutdown, PWM 0 sent")

#!/usr/bin/env python3
"""rostest: the thesis's drive chain stalls at the docking's slow speeds (thesis 6.1).

A stall, as a person at the robot sees it: for STALL_TIME of sim time the docking asks the robot
to move (cmd_vel |v| >= MOVE_CMD), the PI controller sends a PWM that is not zero but below the
simulated motors' dead band (from the bridge's drive_chain parameters), and the robot stands
still on ground truth (|v| < STILL_SPEED)."""
import sys
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist, Vector3
from nav_msgs.msg import Odometry

from autocharge.sim.firmware_drive import DriveChainConfig
from budget import sim_budget, wait_sim

MOVE_CMD = 0.03      # [m/s] the docking asks for motion
STILL_SPEED = 0.005  # [m/s] the robot stands still
STALL_TIME = 3.0     # [s] sim time the three hold together


class StallTest(unittest.TestCase):
    def test_stall_below_dead_band(self):
        rospy.init_node("test_firmware_stall")
        names = [f for f in DriveChainConfig.__dataclass_fields__]
        chain = DriveChainConfig(**{n: rospy.get_param("/pybullet_bridge/drive_chain/" + n)
                                    for n in names if rospy.has_param("/pybullet_bridge/drive_chain/" + n)})
        dead_band = chain.deadband_pwm
        state = {"cmd": 0.0, "pwm": (0.0, 0.0), "since": None, "found": None, "max_pwm": 0.0}

        def on_cmd(m):
            state["cmd"] = m.linear.x

        def on_pwm(m):
            state["pwm"] = (m.x, m.y)

        def on_truth(m):
            t, v = m.header.stamp.to_sec(), m.twist.twist.linear.x
            pwm = max(abs(state["pwm"][0]), abs(state["pwm"][1]))
            stalled = (abs(state["cmd"]) >= MOVE_CMD and 0.0 < pwm < dead_band
                       and abs(v) < STILL_SPEED)
            if not stalled:
                state["since"] = None
                return
            state["max_pwm"] = max(state["max_pwm"], pwm)
            if state["since"] is None:
                state["since"] = t
            elif t - state["since"] >= STALL_TIME and state["found"] is None:
                state["found"] = (state["since"], t, state["max_pwm"])

        rospy.Subscriber("cmd_vel", Twist, on_cmd)
        rospy.Subscriber("motor_pwm", Vector3, on_pwm)
        rospy.Subscriber("ground_truth/odom", Odometry, on_truth)
        wait_sim(lambda: state["found"] is not None, sim_budget())
        self.assertIsNotNone(state["found"], "no stall of %.1f s below the dead band %.0f PWM"
                             % (STALL_TIME, dead_band))
        since, until, pwm = state["found"]
        rospy.loginfo("STALL from t=%.2f s to %.2f s: PWM up to %.0f < dead band %.0f, robot still",
                      since, until, pwm, dead_band)
        self.assertGreater(dead_band, 150.0, "not the thesis's chain: dead band %.0f" % dead_band)


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_firmware_stall", StallTest, sys.argv)

#!/usr/bin/env python3
"""rostest: the docking node's debugging topics (``dock_pose``, ``filtered_dock_pose``,
``staging_pose``) and detection on demand (``enable_detection``) in the simulation.

The docking node manages detection here (``manage_detection`` true, as on the robot), so the
simulation runs without lockstep (sim time at real-time pace): with lockstep, sim time would
wait for the detector's answer to each frame, which an idle detector does not give. The test:

1. no goal: enable_detection is false (latched, from the docking node); for IDLE_SIM of sim
   time camera frames come (camera_info, published with each image) and no ar_pose_marker;
   the detector's CPU (utime + stime of /proc/<pid>/stat) per camera frame stays below
   IDLE_CPU;
2. a dock_robot goal: enable_detection true, ar_pose_marker again, the detector's CPU per
   marker message ACTIVE_CPU above the idle one per frame; the three poses come in odom, finite, planar, and where the station is (the
   dock database's pose in world; odom = world here, as tf says): the staging pose
   staging_distance + camera_x in front of the station, facing it;
3. the goal cancelled: enable_detection false, no ar_pose_marker for IDLE_SIM again.
"""
import math
import os
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Bool

from autocharge.docking.database import load_docks
from autocharge.geometry import wrap_angle, yaw_from_quaternion
from autocharge.msg import AlvarMarkers, DockAction, DockGoal
from autocharge.robot_model import package_robot
from budget import STARTUP, sim_budget, wait_sim
from nodes import node_pid

CAMERA_X = package_robot().camera_x  # [m] camera_link ahead of base_link (the URDF's)
POSE_TOPICS = ("dock_pose", "filtered_dock_pose", "staging_pose")
IDLE_SIM = 3.0       # [s] sim time the idle detector is watched
SETTLE_SIM = 0.5     # [s] sim time for enable_detection to reach the detector
IDLE_CPU = 0.003     # [s] detector CPU per camera frame while disabled, at most: under half a
#                      detection's (images unread; /clock, /tf and camera_info still are:
#                      0.7 ms a frame idle, 1.3 ms beside a load average of 14). Per frame, not per wall second, so
#                      that a loaded machine's slower sim time changes neither figure
ACTIVE_CPU = 0.0015  # [s] CPU per marker message a detection adds at least (measured: about
#                      4 ms a 640x480 frame)
ACTIVE_FRAMES = 20   # [-] marker messages the active CPU is measured over
MIN_FRAMES = 0.3     # [-] share of the camera rate that must come while idle (a loaded machine)
POSES = 10           # [-] messages of each pose topic before they are judged
GOAL_SIM = 20.0      # [s] sim time for the poses to come
POSITION_TOL = 0.10  # [m] a measured / filtered station position against the true one
YAW_TOL = 0.10       # [rad] its heading against the true one
GEOMETRY_TOL = 1e-3  # [m], [rad] staging pose against the filtered station (same estimate)


def cpu_seconds(pid):
    """[s] user + system CPU time of process ``pid`` so far (/proc/<pid>/stat)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def planar(pose):
    """(x [m], y [m], yaw [rad]) of a geometry_msgs/Pose."""
    q = pose.orientation
    return pose.position.x, pose.position.y, yaw_from_quaternion((q.x, q.y, q.z, q.w))


class Recorder:
    """Counts and the last messages of the topics the test watches (thread-safe)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.frames = 0      # camera_info messages: one per camera image
        self.markers = 0     # ar_pose_marker messages
        self.enabled = None  # enable_detection's last value
        self.poses = {name: [] for name in POSE_TOPICS}
        rospy.Subscriber("camera/camera_info", CameraInfo, self.count("frames"), queue_size=10)
        rospy.Subscriber("ar_pose_marker", AlvarMarkers, self.count("markers"), queue_size=10)
        rospy.Subscriber("enable_detection", Bool, self.on_enable, queue_size=10)
        for name in POSE_TOPICS:
            rospy.Subscriber(name, PoseStamped, self.on_pose(name), queue_size=50)

    def count(self, attr):
        def cb(_msg):
            with self.lock:
                setattr(self, attr, getattr(self, attr) + 1)
        return cb

    def on_enable(self, msg):
        with self.lock:
            self.enabled = msg.data

    def on_pose(self, name):
        def cb(msg):
            with self.lock:
                self.poses[name].append(msg)
        return cb

    def counts(self):
        with self.lock:
            return self.frames, self.markers


class DebugTopicsTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_debug_topics")
        self.rec = Recorder()
        self.dock = actionlib.SimpleActionClient("dock_robot", DockAction)
        self.assertTrue(self.dock.wait_for_server(rospy.Duration(STARTUP)), "no action server")
        deadline = time.monotonic() + STARTUP  # the detector may still be starting
        self.pid = node_pid("/tag_detector")
        while self.pid is None and time.monotonic() < deadline:
            time.sleep(0.1)
            self.pid = node_pid("/tag_detector")
        self.assertIsNotNone(self.pid, "tag_detector does not answer")
        self.station = load_docks(rospy.get_param("~docks_file"))["station"]
        self.camera_rate = rospy.get_param("/pybullet_bridge/camera_rate")  # [Hz] sim time
        self.tf = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf)

    def test_scenario(self):
        t0 = rospy.get_time()
        self.assertTrue(wait_sim(lambda: self.rec.enabled is False, IDLE_SIM),
                        "enable_detection not false without a goal: %s" % self.rec.enabled)
        idle = self.assert_idle("before the goal")
        try:
            active = self.assert_active()
            rospy.loginfo("test_debug_topics: detector CPU idle %.2f ms a frame, active %.2f ms",
                          1e3 * idle, 1e3 * active)
            self.assert_poses()
        finally:
            # also on a failure: a goal still running when the launch ends races its shutdown
            self.dock.cancel_goal()
        self.assertTrue(wait_sim(lambda: self.rec.enabled is False, IDLE_SIM),
                        "enable_detection not false after the goal")
        self.assert_idle("after the goal")
        used = rospy.get_time() - t0
        self.assertLessEqual(used, sim_budget(), "the scenario took %.1f s of sim time" % used)

    def assert_idle(self, when):
        """No ar_pose_marker while frames come, the detector's CPU near zero: its share."""
        wait_sim(lambda: False, SETTLE_SIM)
        frames0, markers0 = self.rec.counts()
        t0, cpu0 = rospy.get_time(), cpu_seconds(self.pid)
        wait_sim(lambda: rospy.get_time() - t0 >= IDLE_SIM, IDLE_SIM + 1.0)
        frames, markers = self.rec.counts()
        sim, frames = rospy.get_time() - t0, frames - frames0
        cpu = (cpu_seconds(self.pid) - cpu0) / max(frames, 1)
        rospy.loginfo("test_debug_topics: idle %s: %d frames, %d markers in %.1f s of sim time, "
                      "detector CPU %.2f ms a frame", when, frames, markers - markers0, sim,
                      1e3 * cpu)
        self.assertGreaterEqual(frames, MIN_FRAMES * self.camera_rate * sim,
                                "%s: too few camera frames while idle" % when)
        self.assertEqual(markers - markers0, 0, "%s: ar_pose_marker while disabled" % when)
        self.assertLess(cpu, IDLE_CPU, "%s: detector CPU %.2f ms a frame while disabled"
                        % (when, 1e3 * cpu))
        self.idle_cpu = cpu
        return cpu

    def assert_active(self):
        """A goal: detection on, ar_pose_marker again, the detector's CPU up: its share."""
        self.dock.send_goal(DockGoal("station", 0.0))
        self.assertTrue(wait_sim(lambda: self.rec.enabled is True, GOAL_SIM),
                        "enable_detection not true during a goal")
        markers0 = self.rec.counts()[1]
        self.assertTrue(wait_sim(lambda: self.rec.counts()[1] > markers0 + 5, GOAL_SIM),
                        "no ar_pose_marker during the goal")
        markers0, cpu0 = self.rec.counts()[1], cpu_seconds(self.pid)
        self.assertTrue(wait_sim(lambda: self.rec.counts()[1] >= markers0 + ACTIVE_FRAMES,
                                 GOAL_SIM), "ar_pose_marker stopped during the goal")
        cpu = (cpu_seconds(self.pid) - cpu0) / (self.rec.counts()[1] - markers0)
        self.assertGreater(cpu, self.idle_cpu + ACTIVE_CPU,
                           "detector CPU %.2f ms a frame while enabled, %.2f ms idle"
                           % (1e3 * cpu, 1e3 * self.idle_cpu))
        return cpu

    def assert_poses(self):
        rec = self.rec
        self.assertTrue(wait_sim(lambda: all(len(rec.poses[n]) >= POSES for n in POSE_TOPICS),
                                 GOAL_SIM),
                        "too few poses: %s" % {n: len(rec.poses[n]) for n in POSE_TOPICS})
        with rec.lock:
            poses = {n: list(rec.poses[n]) for n in POSE_TOPICS}
        # odom in world (the identity in this simulation, but taken from tf)
        t = self.tf.lookup_transform("world", "odom", rospy.Time(0), rospy.Duration(5.0))
        q = t.transform.rotation
        ox, oy = t.transform.translation.x, t.transform.translation.y
        oyaw = yaw_from_quaternion((q.x, q.y, q.z, q.w))

        def in_world(p):
            x, y, yaw = planar(p.pose)
            return (ox + math.cos(oyaw) * x - math.sin(oyaw) * y,
                    oy + math.sin(oyaw) * x + math.cos(oyaw) * y, wrap_angle(oyaw + yaw))

        s = self.station
        for name in POSE_TOPICS:
            for msg in poses[name]:
                p = msg.pose
                values = (p.position.x, p.position.y, p.position.z, p.orientation.x,
                          p.orientation.y, p.orientation.z, p.orientation.w)
                self.assertEqual(msg.header.frame_id, "odom", name)
                self.assertTrue(all(math.isfinite(v) for v in values), "%s: %s" % (name, values))
                self.assertEqual((p.position.z, p.orientation.x, p.orientation.y), (0.0, 0.0, 0.0),
                                 "%s: not planar" % name)
        for name in ("dock_pose", "filtered_dock_pose"):
            for msg in poses[name]:
                x, y, yaw = in_world(msg)
                self.assertLess(math.hypot(x - s.x, y - s.y), POSITION_TOL,
                                "%s (%.3f, %.3f) m, the station at (%.3f, %.3f) m"
                                % (name, x, y, s.x, s.y))
                self.assertLess(abs(wrap_angle(yaw - s.yaw)), YAW_TOL, "%s: yaw %.3f" % (name, yaw))
        # the staging pose of the same cycle's filtered station: staging_distance + camera_x
        # along the station's x axis, facing it; against the truth as above
        by_stamp = {m.header.stamp: m for m in poses["filtered_dock_pose"]}
        matched = 0
        reach = s.staging_distance + CAMERA_X
        for msg in poses["staging_pose"]:
            x, y, yaw = in_world(msg)
            tx, ty = s.x + reach * math.cos(s.yaw), s.y + reach * math.sin(s.yaw)
            self.assertLess(math.hypot(x - tx, y - ty), POSITION_TOL + reach * YAW_TOL,
                            "staging pose (%.3f, %.3f) m, expected (%.3f, %.3f) m" % (x, y, tx, ty))
            self.assertLess(abs(wrap_angle(yaw - s.yaw - math.pi)), YAW_TOL, "staging yaw %.3f" % yaw)
            station = by_stamp.get(msg.header.stamp)
            if station is None:
                continue
            matched += 1
            fx, fy, fyaw = in_world(station)
            self.assertAlmostEqual(math.hypot(x - fx, y - fy), reach, delta=GEOMETRY_TOL)
            self.assertAlmostEqual(wrap_angle(math.atan2(y - fy, x - fx) - fyaw), 0.0,
                                   delta=GEOMETRY_TOL)
            self.assertAlmostEqual(abs(wrap_angle(yaw - fyaw)), math.pi, delta=GEOMETRY_TOL)
        self.assertGreater(matched, 0, "no staging pose at a filtered station's stamp")


if __name__ == "__main__":
    rostest.rosrun("autocharge", "test_debug_topics", DebugTopicsTest, sys.argv)

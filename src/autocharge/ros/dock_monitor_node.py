"""dock_monitor node (simulation only): judges a docking run from the ground truth.

Subscribes ``ground_truth/odom`` (nav_msgs/Odometry, world -> base_link), ``ground_truth/contact``
(std_msgs/Bool), ``docking_state`` (autocharge/DockingState) and ``wall_timeouts``
(diagnostic_msgs/KeyValue: the expired wall-clock waits of each node, see
autocharge.ros.wall_timeouts, reported in the result); reads the static transforms
``world -> station`` and ``base_link -> camera_link`` once from tf. Publishes ``robot_path``
(nav_msgs/Path, for rviz's trace) and, when the run ends, ``dock_result`` (std_msgs/String with
one JSON object, latched), writes it to ``~result_file`` and logs the summary line.
"""
import json
import math
import threading
import time
from dataclasses import dataclass

import rospy
import tf2_ros
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Bool, String

from autocharge import geometry
from autocharge.config import check
from autocharge.evaluation import DockEvaluator, EvaluationConfig, summary_line
from autocharge.msg import AlvarMarkers, DockingState
from autocharge.ros import params
from autocharge.ros.conversions import pose_to_matrix, transform_to_matrix
from autocharge.ros.wall_timeouts import TOPIC as WALL_TIMEOUTS

# every ground-truth sample and frame is judged, however far the monitor lags (a dropped
# sample would change the path length and could change when the outcome is seen)
QUEUE = 100000


@dataclass
class MonitorConfig:
    world_frame: str = "world"
    station_frame: str = "station"
    base_frame: str = "base_link"
    camera_frame: str = "camera_link"
    result_file: str = ""            # JSON result written here when set
    shutdown_on_result: bool = False  # end the node (and a launch with required="true")
    path_spacing: float = 0.02       # [m] minimum distance between poses of robot_path
    marker_id: int = 0               # [-] the station's tag, for counting missed frames

    def __post_init__(self):
        self.path_spacing = check("path_spacing", self.path_spacing, 0.0)


class DockMonitorNode:
    def __init__(self):
        self.cfg = params.load(MonitorConfig)
        self.evaluator = DockEvaluator(params.load(EvaluationConfig))
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.t_station_world = None
        self.t_base_camera = None
        self.phase = "waiting"
        self.contact = False
        # camera frames the detector answered: stamp [s] -> the station's tag was in it. Counted
        # by stamp between the run's start and end, so that a frame sent again while the
        # simulation waits for the pipeline, or an answer still in flight, counts the same always
        self.frames = {}
        self.wall_start = None
        self.wall_timeouts = {}  # node -> wall-clock waits that expired there
        self.wall_timeouts_before = {}  # the same when the run started (start-up waits)
        self.sim_start = None
        self.path = Path()
        self.path.header.frame_id = self.cfg.world_frame
        self.path_pub = rospy.Publisher("robot_path", Path, queue_size=1, latch=True)
        self.result_pub = rospy.Publisher("dock_result", String, queue_size=1, latch=True)
        rospy.Subscriber("ar_pose_marker", AlvarMarkers, self.on_markers, queue_size=QUEUE)
        rospy.Subscriber("docking_state", DockingState, self.on_state, queue_size=QUEUE)
        rospy.Subscriber("ground_truth/contact", Bool, self.on_contact, queue_size=QUEUE)
        rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=QUEUE)
        rospy.Subscriber(WALL_TIMEOUTS, KeyValue, self.on_wall_timeouts, queue_size=20)

    def on_wall_timeouts(self, msg):
        if self.evaluator.outcome is None:
            self.wall_timeouts[msg.key] = int(msg.value)

    def on_state(self, msg):
        self.phase = msg.phase

    def on_markers(self, msg):
        if self.evaluator.outcome is None:
            self.frames[msg.header.stamp.to_sec()] = any(m.id == self.cfg.marker_id
                                                         for m in msg.markers)

    def on_contact(self, msg):
        self.contact = self.contact or msg.data  # latched: a touch is never forgotten

    def static_transforms(self):
        if self.t_station_world is None:
            try:
                self.t_station_world = geometry.invert(transform_to_matrix(self.tf_buffer.lookup_transform(
                    self.cfg.world_frame, self.cfg.station_frame, rospy.Time(0)).transform))
                self.t_base_camera = transform_to_matrix(self.tf_buffer.lookup_transform(
                    self.cfg.base_frame, self.cfg.camera_frame, rospy.Time(0)).transform)
                # static, read once: stop listening (every /tf message cost both sides time)
                self.tf_listener.unregister()
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                    tf2_ros.ExtrapolationException) as e:
                self.t_station_world = None
                rospy.logwarn_throttle(5.0, "dock_monitor: waiting for static transforms: %s" % e)
                return False
        return True

    def on_truth(self, msg):
        if self.evaluator.outcome is not None or not self.static_transforms():
            return
        t = msg.header.stamp.to_sec()
        if self.wall_start is None:
            self.wall_start, self.sim_start = time.monotonic(), t
            self.wall_timeouts_before = dict(self.wall_timeouts)
        t_world_base = pose_to_matrix(msg.pose.pose)
        cam = self.t_station_world @ t_world_base @ self.t_base_camera
        x, y = cam[0, 3], cam[1, 3]
        yaw = math.atan2(cam[1, 0], cam[0, 0])
        speed = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        self.extend_path(msg)
        outcome = self.evaluator.update(t, x, y, yaw, speed, self.phase, self.contact)
        if outcome is not None:
            self.finish(outcome, t)

    def extend_path(self, msg):
        p = msg.pose.pose.position
        if self.path.poses:
            q = self.path.poses[-1].pose.position
            if math.hypot(p.x - q.x, p.y - q.y) < self.cfg.path_spacing:
                return
        self.path.poses.append(PoseStamped(header=msg.header, pose=msg.pose.pose))
        self.path.header.stamp = msg.header.stamp
        self.path_pub.publish(self.path)

    def finish(self, outcome, t):
        wall = time.monotonic() - self.wall_start
        rtf = (t - self.sim_start) / wall if wall > 0 else float("nan")
        line = summary_line(outcome, rtf)
        waits = {k: v - self.wall_timeouts_before.get(k, 0) for k, v in self.wall_timeouts.items()}
        frames = [seen for stamp, seen in self.frames.items() if self.sim_start <= stamp <= t]
        result = dict(outcome._asdict(), docked=outcome.docked, real_time_factor=rtf, summary=line,
                      frames=len(frames), frames_missed=frames.count(False),
                      wall_timeouts=sum(waits.values()), wall_timeouts_by_node=waits)
        rospy.loginfo("dock_monitor: %s", line)
        self.result_pub.publish(String(data=json.dumps(result)))
        if self.cfg.result_file:
            with open(self.cfg.result_file, "w") as f:
                json.dump(result, f, indent=1)
        if self.cfg.shutdown_on_result:
            # wall-clock timer: the result topic gets out even if sim time stops
            threading.Timer(0.5, rospy.signal_shutdown, args=("run ended",)).start()

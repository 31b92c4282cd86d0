"""tag_detector node: camera images -> ar_pose_marker, like ar_track_alvar's
``individualMarkersNoKinect`` (thesis 4.2.1), on autocharge.perception.detector.TagDetector.

Subscribes ``camera_image`` (sensor_msgs/Image) and ``camera_info`` (sensor_msgs/CameraInfo).
Publishes for every processed frame ``ar_pose_marker`` (autocharge/AlvarMarkers, stamp of the
image, poses in ``~output_frame``; an empty list when no tag is seen), for each tag in it
``ar_marker_<id>/pose`` (geometry_msgs/PoseWithCovarianceStamped: the same pose with its
covariance, which AlvarMarker has no field for), tf ``<image frame> -> ar_marker_<id>`` and
``visualization_marker`` (visualization_msgs/Marker, a thin box of the tag's size per tag).

Detection on demand, as ar_track_alvar's ``enable_detection`` (std_msgs/Bool): while false the
node is unsubscribed from ``camera_image`` (as ar_track_alvar shuts its subscriber down: not
even the images are read), processes and publishes nothing; true again and it subscribes anew,
the next image is processed. It starts enabled (without a publisher of the topic it always
is: a bag, a lockstep simulation); the docking node disables it between goals on the robot.

Every decoded tag's pose is published, as ar_track_alvar does. Its confidence [%] is 0 when the
orientation is not trusted (autocharge.perception.detector: ambiguous, the mirror pose not ruled out);
such a pose is drawn amber and kept off tf. ``~publish_ambiguous`` false leaves them out.
With ``~odom_frame`` the previous pose of a tag is carried to the next frame through tf's
camera motion in that frame; otherwise the camera counts as still between frames.

Bad input is named in the log (throttled) and ignored: an image of another size than
camera_info's or of an encoding not handled is dropped; a camera_info that cannot be used (zeros
in K) keeps the last good calibration; an image stamped before the last one (the clock jumped
back: a replayed bag restarted) is processed, without the tracked poses of the old time line.
"""
import dataclasses
import threading

import cv2
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TransformStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool
from visualization_msgs.msg import Marker

from autocharge.config import ConfigError, check
from autocharge.perception.detector import DetectionInputError, DetectorConfig, TagDetector
from autocharge.msg import AlvarMarker, AlvarMarkers
from autocharge.ros import params
from autocharge.ros.publishers import Publisher, TransformBroadcaster, sync_publisher
from autocharge.ros.wall_timeouts import WallTimeouts, lookup_transform
from autocharge.ros.conversions import image_to_numpy, matrix_to_pose, matrix_to_transform, \
    transform_to_matrix

# distortion models solvePnP understands (an empty one means none)
_DISTORTION_MODELS = ("", "plumb_bob", "rational_polynomial")
_BGR_ENCODINGS = ("bgr8", "bgra8")
_TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException,
              tf2_ros.ExtrapolationException)


@dataclasses.dataclass
class DetectorParams:
    """The node's own private parameters, in ar_track_alvar's names and units. The detector
    core's (autocharge.perception.detector.DetectorConfig: dictionary, corner_refinement,
    max_track_error, ...) are read from the same namespace into that dataclass, but for the two
    that ar_track_alvar names its own way (``core()``). config/detector.yaml documents each."""
    marker_size: float = 15.0            # [cm] edge of the black square (ar_track_alvar unit)
    output_frame: str = ""               # frame of the published poses; "" = the image's frame
    max_frequency: float = 30.0          # [Hz] frames closer together (by stamp) are dropped
    max_new_marker_error: float = 0.35   # [-] -> DetectorConfig.max_border_error_rate
    odom_frame: str = ""                 # fixed frame the camera motion is taken from; "" none
    publish_ambiguous: bool = True       # publish poses of untrusted orientation, confidence 0
    tf_timeout: float = 0.1              # [s] wait for image frame -> output_frame in tf

    def __post_init__(self):
        self.marker_size = check("marker_size", self.marker_size, 0.0, low_open=True)
        self.max_frequency = check("max_frequency", self.max_frequency, 0.0, low_open=True)
        self.max_new_marker_error = check("max_new_marker_error", self.max_new_marker_error,
                                          0.0, 1.0)
        self.tf_timeout = check("tf_timeout", self.tf_timeout, 0.0)
        if not isinstance(self.publish_ambiguous, bool):
            raise ConfigError("parameter publish_ambiguous=%r is not a bool"
                              % (self.publish_ambiguous,))
        self.output_frame = str(self.output_frame).lstrip("/")
        self.odom_frame = str(self.odom_frame).lstrip("/")

    def core(self):
        """The DetectorConfig fields these parameters give: {field: value} in its units."""
        return {"marker_size": self.marker_size / 100.0,       # [cm] -> [m]
                "max_border_error_rate": self.max_new_marker_error}


def camera_from_info(info):
    """(K 3x3, D, width, height) of a CameraInfo; ValueError when it cannot be used."""
    k = np.asarray(info.K, dtype=float).reshape(3, 3)
    if not np.all(np.isfinite(k)) or k[0, 0] <= 0 or k[1, 1] <= 0:
        raise ValueError("camera_info K=%s is not calibrated" % (list(info.K),))
    if info.D and info.distortion_model not in _DISTORTION_MODELS:
        raise ValueError("camera_info distortion model %r not supported (plumb_bob, "
                         "rational_polynomial)" % (info.distortion_model,))
    return k, np.asarray(info.D, dtype=float), info.width, info.height


def rotate_covariance(covariance, rotation):
    """6x6 pose covariance (x, y, z, rotations about x, y, z) expressed in a frame turned by
    the 3x3 ``rotation`` (new frame <- old frame): both blocks turn alike."""
    a = np.zeros((6, 6))
    a[:3, :3] = a[3:, 3:] = rotation
    return a @ covariance @ a.T


class DetectorNode:
    def __init__(self):
        self.cfg = params.load(DetectorParams, DetectorConfig)
        core = params.load(DetectorConfig, DetectorParams, given=self.cfg.core())
        self.detector = TagDetector(core)
        self.size = core.marker_size  # [m]
        self.period = 1.0 / self.cfg.max_frequency  # [s]
        self.camera = None         # (K, D, width, height) of the latest camera_info
        self.last_stamp = None     # [s] stamp of the last processed frame
        self.last_out = None       # its AlvarMarkers, answered again to a repeat of the frame
        self.seen_ids = set()
        self.timeouts = WallTimeouts()
        self.cov_pubs = {}         # id -> publisher of ar_marker_<id>/pose
        self.tf_buffer = tf2_ros.Buffer(rospy.Duration(10.0))
        # tf only when a transform can be needed: each /tf message would cost this node time on
        # a lockstep simulation's path (and unregistering a listener later makes rospy log an
        # ERROR when its connection still reads)
        self.tf_listener = (tf2_ros.TransformListener(self.tf_buffer, tcp_nodelay=True)
                            if self.cfg.odom_frame or self.cfg.output_frame else None)
        self.tf_pub = TransformBroadcaster()
        # written in this thread: the docking node (and a lockstep simulation) waits for it
        self.pub = sync_publisher("ar_pose_marker", AlvarMarkers)
        self.viz_pub = Publisher("visualization_marker", Marker, queue_size=5)
        rospy.Subscriber("camera_info", CameraInfo, self.on_info, queue_size=1, tcp_nodelay=True)
        self.enable_lock = threading.Lock()  # enable_detection's callback against itself
        self.image_sub = None
        self.subscribe_images()
        rospy.Subscriber("enable_detection", Bool, self.on_enable, queue_size=1)

    def subscribe_images(self):
        # large buff_size: with queue_size=1 rospy otherwise keeps serving old, queued images
        self.image_sub = rospy.Subscriber("camera_image", Image, self.on_image, queue_size=1,
                                          buff_size=2 ** 24, tcp_nodelay=True)

    def on_info(self, info):
        try:
            self.camera = camera_from_info(info)
        except ValueError as e:
            # one bad message does not undo a good calibration
            rospy.logwarn_throttle(5.0, "tag_detector: %s: ignored, %s" % (
                e, "keeping the last good one" if self.camera is not None else "none yet"))

    def on_enable(self, msg):
        """enable_detection: subscribe to the images (true) or unsubscribe (false)."""
        with self.enable_lock:
            if msg.data == (self.image_sub is not None):
                return
            if msg.data:
                self.subscribe_images()
            else:
                self.image_sub.unregister()
                self.image_sub = None
        rospy.loginfo("tag_detector: detection %s", "enabled" if msg.data else
                      "disabled: camera_image unsubscribed until enable_detection is true")

    def camera_motion(self, frame, stamp):
        """(t [s] for tracking, T_odom_camera or None): tracking off (t None) when odom_frame
        is set but tf has no camera pose at the stamp."""
        if not self.cfg.odom_frame:
            return stamp.to_sec(), None
        try:
            return stamp.to_sec(), transform_to_matrix(lookup_transform(
                self.tf_buffer, self.cfg.odom_frame, frame, stamp, self.cfg.tf_timeout,
                self.timeouts))
        except _TF_ERRORS as e:
            rospy.logwarn_throttle(5.0, "tag_detector: no tf %s -> %s at the image stamp, "
                                   "frame not tracked: %s" % (self.cfg.odom_frame, frame, e))
            return None, None

    def on_image(self, msg):
        if self.image_sub is None:
            return  # an image read just before the unsubscription: idle, not processed
        t = msg.header.stamp.to_sec()
        # 5 % slack so a camera at exactly max_frequency is not halved by stamp jitter;
        # a stamp going backwards (sim or bag restart) is processed
        if self.last_stamp is not None and 0.0 < t - self.last_stamp < 0.95 * self.period:
            return
        if t == self.last_stamp and self.last_out is not None:
            # a frame sent again with the same stamp (a lockstep simulation's start frame):
            # the same answer again, not a second detection (nor tf data repeated at one stamp)
            self.pub.publish(self.last_out)
            return
        if self.last_stamp is not None and t < self.last_stamp:
            rospy.logwarn_throttle(5.0, "tag_detector: image stamped t=%.3f s after one at "
                                   "t=%.3f s: time jumped back, tracking restarted"
                                   % (t, self.last_stamp))
            self.detector.reset_tracks()
        if self.camera is None:
            rospy.logwarn_throttle(5.0, "tag_detector: no usable camera_info yet, image dropped")
            return
        frame = msg.header.frame_id.lstrip("/")
        k, d, width, height = self.camera
        if not frame:
            rospy.logwarn_throttle(5.0, "tag_detector: image without frame_id, dropped")
            return
        if (width, height) != (msg.width, msg.height) and width and height:
            rospy.logwarn_throttle(5.0, "tag_detector: image %dx%d but camera_info %dx%d, dropped"
                                   % (msg.width, msg.height, width, height))
            return
        track_t, t_odom_cam = self.camera_motion(frame, msg.header.stamp)
        try:
            image = image_to_numpy(msg)
            color = "bgr" if msg.encoding in _BGR_ENCODINGS else "rgb"
            detections = self.detector.detect(image, k, d, color=color, t=track_t,
                                              T_fixed_camera=t_odom_cam)
        except (ValueError, DetectionInputError, cv2.error) as e:
            rospy.logwarn_throttle(5.0, "tag_detector: bad image: %s" % e)
            return
        if self.last_stamp is None:
            rospy.loginfo("tag_detector: processing %dx%d %s images in frame %s, poses in %s",
                          msg.width, msg.height, msg.encoding, frame,
                          self.cfg.output_frame or frame)
        self.last_stamp = t
        self.publish(msg.header.stamp, frame, detections)

    def publish(self, stamp, frame, detections):
        out_frame = self.cfg.output_frame or frame
        out = AlvarMarkers()
        out.header.stamp, out.header.frame_id = stamp, out_frame
        used = []
        for det in detections:
            if det.ok or (self.cfg.publish_ambiguous and det.ambiguous):
                used.append(det)
            elif det.ambiguous:  # expected far away or seen square-on: not a fault
                rospy.logdebug("tag_detector: tag %d withheld: %s", det.id, det.reason)
            else:
                rospy.logwarn_throttle(5.0, "tag_detector: tag %d without pose: %s"
                                       % (det.id, det.reason))
        t_out_cam = np.eye(4)
        if used and out_frame != frame:
            try:
                t_out_cam = transform_to_matrix(lookup_transform(
                    self.tf_buffer, out_frame, frame, stamp, self.cfg.tf_timeout, self.timeouts))
            except _TF_ERRORS as e:
                rospy.logwarn_throttle(5.0, "tag_detector: no tf %s -> %s at the image stamp, "
                                       "markers dropped: %s" % (frame, out_frame, e))
                used = []
        for det in used:
            marker = AlvarMarker(id=det.id, confidence=det.confidence)
            marker.header = out.header
            marker.pose = PoseStamped(header=out.header,
                                      pose=matrix_to_pose(t_out_cam @ det.T_best))
            out.markers.append(marker)
        # ar_pose_marker first: the docking node waits for it (a lockstep simulation waits for
        # the docking node); the covariance, tf and rviz topics are for other readers
        self.pub.publish(out)
        self.last_out = out
        transforms = []
        for det, marker in zip(used, out.markers):
            self.publish_covariance(det, marker.pose, t_out_cam[:3, :3])
            if det.ok:  # tf has no confidence field: an untrusted rotation stays off it
                tf = TransformStamped(transform=matrix_to_transform(det.T_best))
                tf.header.stamp, tf.header.frame_id = stamp, frame
                tf.child_frame_id = "ar_marker_%d" % det.id
                transforms.append(tf)
            self.viz_pub.publish(self.box(det, stamp, frame))
            if det.id not in self.seen_ids:
                self.seen_ids.add(det.id)
                rospy.loginfo("tag_detector: tag %d first seen at %.2f m (%.0f px, confidence %d)",
                              det.id, float(np.linalg.norm(det.T_best[:3, 3])), det.side,
                              marker.confidence)
        if transforms:
            self.tf_pub.sendTransform(transforms)

    def publish_covariance(self, det, pose, rotation):
        """ar_marker_<id>/pose: the marker's pose with its covariance, in the output frame."""
        pub = self.cov_pubs.get(det.id)
        if pub is None:
            pub = self.cov_pubs[det.id] = Publisher(
                "ar_marker_%d/pose" % det.id, PoseWithCovarianceStamped, queue_size=5)
        msg = PoseWithCovarianceStamped(header=pose.header)
        msg.pose.pose = pose.pose
        msg.pose.covariance = rotate_covariance(det.covariance, rotation).ravel().tolist()
        pub.publish(msg)

    def box(self, det, stamp, frame):
        """rviz marker: a thin box of the tag's size on the tag, green (amber if ambiguous)."""
        m = Marker(ns="ar_markers", id=det.id, type=Marker.CUBE, action=Marker.ADD,
                   pose=matrix_to_pose(det.T_best), lifetime=rospy.Duration(1.0))
        m.header.stamp, m.header.frame_id = stamp, frame
        m.scale.x = m.scale.y = self.size
        m.scale.z = 0.05 * self.size
        m.color.r, m.color.g, m.color.b, m.color.a = (0.1, 0.8, 0.1, 0.8) if det.ok \
            else (1.0, 0.6, 0.0, 0.8)
        return m
